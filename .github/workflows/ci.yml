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
      - name: vcan0 for the socketcan tests (fails the job when the runner cannot make one)
        run: |
          sudo apt-get update
          sudo apt-get install -y linux-modules-extra-$(uname -r) can-utils
          sudo modprobe vcan
          sudo ip link add dev vcan0 type vcan
          sudo ip link set up vcan0
          ip -details link show vcan0
      - run: make test
      - name: the multi-process HIL run over vcan0 (the socketcan tests)
        run: DUV_SOCKETCAN=vcan0 .venv/bin/python -m pytest -m socketcan -p no:cacheprovider --durations=0 -rs
