# One way to run everything. Each target creates .venv when missing.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
OUT     ?= out/paper_dual_mode
# The native build of the per-step modules (duv_native/build.py's MODULES): rebuilt when one of them changes.
NATIVE  := $(VENV)/duv-native/manifest.json
NATIVE_SOURCES := $(shell sed -n 's/^    "\(.*\.py\)",$$/\1/p' duv_native/build.py)

.PHONY: venv disk-check native demo test test-quick test-vcan lint types contracts pytest bench clean

venv: $(STAMP) $(NATIVE)

# Each step says what it does and how long the venv has taken so far: a fresh clone spends minutes here, then
# minutes in the native build (which prints its own progress, C file k of n), and silence read as a hang.
$(STAMP): pyproject.toml requirements.lock
	@$(MAKE) --no-print-directory disk-check
	@echo "make venv: [1/3] Python virtual environment in $(VENV)"
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	@date +%s > $(VENV)/.t0
	@echo "make venv: [2/3] upgrading pip"
	$(BIN)/python -m pip install --quiet --upgrade pip
	@echo "make venv: [3/3] installing the project and its pinned dependencies (requirements.lock; pip names each package; a few minutes on a fresh clone) ($$(( $$(date +%s) - $$(cat $(VENV)/.t0) )) s so far)"
	$(BIN)/python -m pip install --progress-bar off -c requirements.lock -e '.[dev]'
	@echo "make venv: installed in $$(( $$(date +%s) - $$(cat $(VENV)/.t0) )) s; next: the native build (make native)"
	touch $(STAMP)

# A fresh venv takes ~2.8 GB (the pinned wheels, the native build) and pip unpacks into TMPDIR meanwhile: a
# full disk fails half-way through pip with "[Errno 28] No space left on device" and leaves a broken .venv, so
# say so before starting. VENV_NEED_MB and TMP_NEED_MB override the thresholds.
VENV_NEED_MB ?= 4000
TMP_NEED_MB  ?= 1000
disk-check:
	@here=$$(df -Pm . | awk 'NR == 2 {print $$4}'); tmp=$$(df -Pm "$${TMPDIR:-/tmp}" | awk 'NR == 2 {print $$4}'); \
	if [ "$$here" -lt $(VENV_NEED_MB) ]; then \
		echo "make venv: $$(pwd) has $$here MB free, a fresh $(VENV) needs $(VENV_NEED_MB) MB (VENV_NEED_MB)" >&2; exit 2; fi; \
	if [ "$$tmp" -lt $(TMP_NEED_MB) ]; then \
		echo "make venv: $${TMPDIR:-/tmp} has $$tmp MB free, pip needs $(TMP_NEED_MB) MB there (TMP_NEED_MB, TMPDIR)" >&2; exit 2; fi

## Compile the per-step modules with mypyc (a few minutes; without a C compiler the Python sources run).
native: $(NATIVE)

$(NATIVE): $(STAMP) $(NATIVE_SOURCES) duv_native/build.py duv_native/__init__.py
	DUV_NATIVE=0 $(BIN)/python -m duv_native.build

## The main job: the paper's dual-mode mission on the in-process bus, with a recording and a report.
demo: $(STAMP) $(NATIVE)
	$(BIN)/duv demo --out $(OUT)

## Everything CI checks: style, types, layering contracts, tests.
test: lint types contracts pytest

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

types: $(STAMP)
	$(BIN)/mypy firmware_py protocol sim hil tools userinput duv_native

contracts: $(STAMP)
	$(BIN)/lint-imports

pytest: $(STAMP) $(NATIVE)
	$(BIN)/python -m pytest

## The quick loop while editing: the tests without the long end-to-end runs (marked slow); no lint or types.
test-quick: $(STAMP) $(NATIVE)
	$(BIN)/python -m pytest -m "not slow"

## The multi-process HIL run over a real vcan0: here directly if vcan0 exists, else inside a small VM.
test-vcan: $(STAMP) $(NATIVE)
	if ip link show vcan0 >/dev/null 2>&1; then \
		DUV_SOCKETCAN=vcan0 $(BIN)/python -m pytest -m socketcan -p no:cacheprovider; \
	else \
		bash hil/vcan/vm_run.sh '$(BIN)/python -m pytest -m socketcan -p no:cacheprovider'; \
	fi

bench: $(STAMP) $(NATIVE)
	$(BIN)/duv bench

clean:
	rm -rf $(VENV) .mypy_cache .ruff_cache .pytest_cache out

## Look at a run: render its telemetry.rrd with the ground-station blueprint to PNG (headless Rerun viewer,
## software Vulkan from Debian's mesa-vulkan-drivers, installed when missing). Runs the mission if needed.
.PHONY: look
look: $(STAMP)
	dpkg -s mesa-vulkan-drivers >/dev/null 2>&1 || apt-get install -y mesa-vulkan-drivers || sudo apt-get install -y mesa-vulkan-drivers
	test -f $(OUT)/telemetry.rrd || $(BIN)/duv demo --out $(OUT)
	$(BIN)/python -m tools.gcs.look $(OUT)/telemetry.rrd $(OUT)/look.png
