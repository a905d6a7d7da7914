# Penumbra: `make demo` renders the Cornell box, `make test` runs every test.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
PIP := $(VENV)/bin/pip
# maturin gets its own target dir so it does not rebuild against `cargo test`.
MATURIN_TARGET := target/maturin
SRC := $(shell find src -name '*.rs') Cargo.toml pyproject.toml
PYSRC := $(shell find python -name '*.py')

BPYENV := .venv-bpy

.PHONY: setup build demo test test-rust test-python test-blender addon bench refs scenes lint clean stress fuzz

$(VENV)/.deps: pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "need $(PYTHON)"; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q "maturin>=1.9.4,<2" "numpy>=1.24,<2" "usd-core>=24.0" "materialx>=1.39,<1.40" "tqdm>=4.60" "pillow>=10" "matplotlib>=3.7" "pytest>=7" "hypothesis>=6"
	touch $@

$(VENV)/.bench-deps: $(VENV)/.deps
	$(PIP) install -q "mitsuba>=3.5" "embreex>=4" "matplotlib>=3.7" "pyradiance>=1.3"
	@# Mitsuba's llvm_ad_rgb variant needs a libLLVM; without it that row says "unavailable"
	-@command -v apt-get >/dev/null 2>&1 && (ls /usr/lib/x86_64-linux-gnu/libLLVM*.so* >/dev/null 2>&1 || \
		(apt-get update -qq && apt-get install -y -qq libllvm19) >/dev/null 2>&1) || true
	touch $@

$(VENV)/.built: $(VENV)/.deps $(SRC) $(PYSRC)
	VIRTUAL_ENV=$(abspath $(VENV)) CARGO_TARGET_DIR=$(MATURIN_TARGET) PATH=$(abspath $(VENV))/bin:$$PATH \
		$(VENV)/bin/maturin develop --release -q
	touch $@

setup: $(VENV)/.built
build: $(VENV)/.built

demo: $(VENV)/.built
	mkdir -p out
	$(VENV)/bin/penumbra render scenes/cornell-box.usda -m pt --spp 256 --size 256x256 \
		-o out/cornell-box.exr --png out/cornell-box.png --report out/cornell-box.json

test: $(VENV)/.built test-rust test-python test-blender

test-rust:
	cargo test --no-fail-fast

test-python: $(VENV)/.built
	$(VENV)/bin/pytest -q tests/python

# Blender as a Python module (bpy 5.0.1 is the newest for Python 3.11; it needs numpy<2)
$(BPYENV)/.deps:
	$(PYTHON) -m venv $(BPYENV)
	$(BPYENV)/bin/pip install -q --upgrade pip
	$(BPYENV)/bin/pip install -q "bpy==5.0.1" "numpy>=1.24,<2" "pytest>=7" "OpenEXR>=3.2"
	touch $@

# the abi3 wheel the Blender extension carries
dist/.wheel: $(VENV)/.deps $(SRC) $(PYSRC)
	VIRTUAL_ENV=$(abspath $(VENV)) CARGO_TARGET_DIR=$(MATURIN_TARGET) PATH=$(abspath $(VENV))/bin:$$PATH \
		$(VENV)/bin/maturin build --release -q -o dist
	touch $@

addon: dist/.wheel
	$(PY) blender_addon/build.py

# only python/ on the path: bpy brings its own numpy
test-blender: $(VENV)/.built $(BPYENV)/.deps addon
	PYTHONPATH=$(abspath python) $(BPYENV)/bin/python -m pytest -q tests/blender

bench: $(VENV)/.built $(VENV)/.bench-deps $(BPYENV)/.deps
	$(PY) benches/run.py
	$(PY) benches/methods.py
	PYTHONPATH=$(abspath python) $(BPYENV)/bin/python benches/materials_cycles.py 1024
	PYTHONPATH=$(abspath python) $(BPYENV)/bin/python benches/blender_export.py 3
	PYTHONPATH=$(abspath python) $(BPYENV)/bin/python benches/viewport.py 2 3
	$(PY) benches/photon.py
	$(PY) benches/ic.py
	$(PY) benches/error_estimate.py
	$(PY) benches/vpl.py
	$(PY) benches/pbgi.py
	$(PY) benches/mlt.py
	$(PY) benches/sppm_metropolis.py
	$(PY) benches/nodes.py

refs: $(VENV)/.built $(VENV)/.bench-deps $(BPYENV)/.deps
	$(PY) tests/refs/make_refs.py
	$(PY) tests/refs/interior_mitsuba.py 8 1024
	PYTHONPATH=$(abspath python) $(BPYENV)/bin/python tests/refs/cycles_materials.py 8192
	PYTHONPATH=$(abspath python) $(BPYENV)/bin/python tests/refs/cycles_visibility.py 8192
	$(PY) tests/refs/photon_refs.py
	$(PY) tests/refs/principled_refs.py
	$(PY) tests/refs/pool_mitsuba_check.py 1024 16

# hard cases (issue #20): every method on every stress scene (the table in README) and 100
# cancellations per method; `make test` runs a fast subset of both
stress:
	PENUMBRA_STRESS=full PENUMBRA_CANCEL_TRIALS=100 cargo test --test stress --test cancel_anywhere -- --nocapture --test-threads 1

# property-based fuzzing of scene ingest and settings, long (`make test`: 40 examples each)
fuzz: $(VENV)/.built
	PENUMBRA_FUZZ_EXAMPLES=2000 $(VENV)/bin/pytest -q tests/python/test_fuzz_ingest.py tests/python/test_fuzz_usd.py

scenes: $(VENV)/.deps
	$(PY) scenes/generate.py

# the Blender-modelled interior (Blender's own USD export; bpy venv)
blender-interior: $(BPYENV)/.deps
	$(BPYENV)/bin/python scenes/make_blender_interior.py

lint:
	cargo fmt --check
	cargo clippy --all-targets -- -D warnings
	cargo clippy --features python -- -D warnings

clean:
	rm -rf target out dist $(VENV) $(BPYENV)
