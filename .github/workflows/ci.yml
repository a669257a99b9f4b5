name: ci
on: [push, pull_request]
jobs:
  test:
    runs-on: ubuntu-latest
    steps:
      - uses: actions/checkout@v4
      - uses: actions/setup-python@v5
        with:
          python-version: "3.11"
      - name: vcan for the socketcan tests
        run: |
          sudo apt-get update && sudo apt-get install -y linux-modules-extra-$(uname -r) can-utils || true
          sudo modprobe vcan && sudo ip link add dev vcan0 type vcan && sudo ip link set up vcan0 || echo "no vcan: socketcan tests will skip"
      - run: make test
