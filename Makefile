# Two commands do all set-up on a fresh machine: `make run` and `make test`.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.x33ftc-installed
NATIVE := build/.x33ftc-native
NATIVE_SRC := $(shell $(PYTHON) tools/build_native.py --sources) x33ftc_ctrl/__init__.py tools/build_native.py
OUT    ?= out

.PHONY: run test lint bench bench-loop bench-gcs bench-campaign native pure clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test]'
	# MAVProxy, the tests' real ground station, without its GUI dependencies
	$(BIN)/python -m pip install --quiet --no-deps 'mavproxy>=1.8.70,<1.9' 'pyserial>=3.5,<4' 'lxml>=5,<7'
	touch $(STAMP)

# the control law compiled in place with mypyc (same sources; X33FTC_PURE=1 runs them
# interpreted); rebuilt whenever a source changes
$(NATIVE): $(STAMP) $(NATIVE_SRC)
	$(BIN)/python tools/build_native.py > build-native.log 2>&1 || { tail -40 build-native.log; exit 1; }
	mkdir -p build && touch $(NATIVE)

native: $(NATIVE)

pure:
	$(BIN)/python tools/build_native.py --clean
	rm -f $(NATIVE)

run: $(NATIVE)
	$(BIN)/x33-sitl main --out $(OUT)

lint: $(NATIVE)
	$(BIN)/ruff check .
	$(BIN)/mypy

test: lint
	$(BIN)/python -m pytest -q

bench: $(NATIVE)
	$(BIN)/python bench/plant_step.py
	$(BIN)/python bench/controller_step.py

# about 20 minutes: 60 s runs in lockstep and in real time, then 1 h simulated for memory
bench-loop: $(NATIVE)
	$(BIN)/python bench/loop_rate.py

# about 5 minutes: lockstep and real time, without and with a ground station, 3 pairs
bench-gcs: $(NATIVE)
	$(BIN)/python bench/gcs_load.py

# about 3 minutes: campaign throughput on 1 worker, all cores and a Dask LocalCluster
bench-campaign: $(NATIVE)
	$(BIN)/python bench/campaign.py

clean:
	rm -f x33ftc_ctrl/*.so x33ftc_ctrl__mypyc.*.so
	rm -rf $(VENV) $(OUT) build dist build-native.log .pytest_cache .mypy_cache .ruff_cache
