# Two commands do all set-up on a fresh machine: `make run` and `make test`.
# Everything they install comes from the lock, uv.lock (docs/install.md): uv itself is
# installed by hash from tools/uv-requirements.txt, then `uv sync --locked` builds .venv.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
UV_ENV := build/uv
UV     := $(UV_ENV)/bin/uv
STAMP  := $(VENV)/.x33ftc-installed
NATIVE := build/.x33ftc-native
NATIVE_SRC := $(shell $(PYTHON) tools/build_native.py --sources) x33ftc_ctrl/__init__.py tools/build_native.py
OUT    ?= out
LATEST ?= .venv-latest

# uv: the project's environment is $(VENV), on this machine's Python, never a downloaded one
export UV_PROJECT_ENVIRONMENT := $(abspath $(VENV))
export UV_PYTHON := $(PYTHON)
export UV_PYTHON_DOWNLOADS := never

# X33FTC_PURE=1 runs the control law's sources interpreted and skips the mypyc build
ifeq ($(X33FTC_PURE),1)
BUILT := $(STAMP)
else
BUILT := $(NATIVE)
endif

.PHONY: run test lint bench bench-loop bench-gcs bench-campaign native pure lock test-latest clean sensors

$(UV): tools/uv-requirements.txt
	test -x $(UV_ENV)/bin/python || $(PYTHON) -m venv $(UV_ENV)
	$(UV_ENV)/bin/python -m pip install --quiet --disable-pip-version-check --require-hashes \
		--no-deps -r tools/uv-requirements.txt
	touch $(UV)

# --locked: refuse (and say so) when pyproject.toml and uv.lock disagree; `make lock` on purpose
$(STAMP): pyproject.toml uv.lock $(UV)
	$(UV) sync --locked --extra test --quiet
	touch $(STAMP)

# the control law compiled in place with mypyc (same sources; X33FTC_PURE=1 runs them
# interpreted); rebuilt whenever a source changes. A failure prints its first error, the
# cause and the way on (tools/build_native.py --explain), the whole log in build-native.log
$(NATIVE): $(STAMP) $(NATIVE_SRC)
	$(BIN)/python tools/build_native.py > build-native.log 2>&1 \
		|| { $(BIN)/python tools/build_native.py --explain build-native.log; exit 1; }
	mkdir -p build && touch $(NATIVE)

native: $(NATIVE)

# the sensor profiles' JSBSim systems, written from aircraft/x33/sensors/profiles.toml
sensors: $(STAMP)
	$(BIN)/python tools/sensor_profiles.py

pure:
	$(BIN)/python tools/build_native.py --clean
	rm -f $(NATIVE)

run: $(BUILT)
	$(BIN)/x33-sitl main --out $(OUT)

lint: $(BUILT)
	$(BIN)/ruff check .
	$(BIN)/mypy
	$(BIN)/lint-imports

test: lint
	$(BIN)/python -m pytest -q

# refresh the lock on purpose: the newest releases pyproject.toml's ranges allow
lock: $(UV)
	$(UV) lock --upgrade

# outside CI's path: the suite on the newest releases the ranges allow, in $(LATEST), the
# lock untouched; the native build is removed after, so the next `make` rebuilds it locked
test-latest: $(UV)
	$(UV) venv --quiet --allow-existing $(LATEST)
	mkdir -p build && $(PYTHON) -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['tool']['uv']['override-dependencies']))" > build/overrides-latest.txt
	VIRTUAL_ENV=$(abspath $(LATEST)) $(UV) pip install --quiet --upgrade --overrides build/overrides-latest.txt -e '.[test]'
	rm -f $(NATIVE)
	$(LATEST)/bin/python -c "import mypy.version; print('test-latest: mypy', mypy.version.__version__)"
	status=0; \
	{ $(LATEST)/bin/python tools/build_native.py > build-native.log 2>&1 \
		|| { $(LATEST)/bin/python tools/build_native.py --explain build-native.log; false; }; } \
	&& $(LATEST)/bin/ruff check . && $(LATEST)/bin/mypy && $(LATEST)/bin/lint-imports \
	&& $(LATEST)/bin/python -m pytest -q || status=$$?; \
	$(LATEST)/bin/python tools/build_native.py --clean > /dev/null; exit $$status

bench: $(BUILT)
	$(BIN)/python bench/plant_step.py
	$(BIN)/python bench/controller_step.py

# about 20 minutes: 60 s runs in lockstep and in real time, then 1 h simulated for memory
bench-loop: $(BUILT)
	$(BIN)/python bench/loop_rate.py

# about 5 minutes: lockstep and real time, without and with a ground station, 3 pairs
bench-gcs: $(BUILT)
	$(BIN)/python bench/gcs_load.py

# about 3 minutes: campaign throughput on 1 worker, all cores and a Dask LocalCluster
bench-campaign: $(BUILT)
	$(BIN)/python bench/campaign.py

clean:
	rm -f x33ftc_ctrl/*.so x33ftc_ctrl__mypyc.*.so
	rm -rf $(VENV) $(LATEST) $(OUT) build dist build-native.log .pytest_cache .mypy_cache .ruff_cache
