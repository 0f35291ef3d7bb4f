# One command sets up and runs the main job (`make bench`), one runs the tests (`make test`).
# Both create .venv from this repository's own files when it is absent or stale.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
LFD := $(PY) -m lfd_sim.cli
GATE_DIR ?= build/gate

.PHONY: setup test lint unit gate bench perf baseline reproduce media clean test-py312 test-platform

LOCK := requirements/lock.txt

# The exact versions of the baseline (requirements/lock.txt) as constraints: make test and
# the gate are bit-reproducible; pyproject.toml itself declares ranges.
$(STAMP): pyproject.toml $(LOCK)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]' -c $(LOCK)
	touch $(STAMP)

setup: $(STAMP)

lint: $(STAMP)
	$(PY) -m ruff check lfd_sim tests benchmarks examples
	$(PY) -m mypy

# The unit suite on every core (pytest-xdist): its tests share no files and results do not
# depend on the order or the process a test runs in. Tests that read one module-scoped run
# are marked as an xdist_group, which `--dist loadgroup` keeps on one worker so the run is
# made once. TEST_JOBS=0 runs the suite in this process.
TEST_JOBS ?= auto
unit: $(STAMP)
	$(PY) -m pytest -q -n $(TEST_JOBS) --dist loadgroup

# The regression gate: the quick suite from scratch, checked against the committed baseline.
gate: $(STAMP)
	rm -rf $(GATE_DIR)
	$(LFD) bench --suite quick --out $(GATE_DIR) --no-cache --no-figure-data
	$(LFD) check --results $(GATE_DIR) --baseline benchmarks/baseline.json

test: lint unit gate

# The same tests and gate on a second numerical platform made on this machine: unpinned,
# with OpenBLAS's Sandybridge kernel (and numpy's native dispatch). The golden tests then
# compare within their tolerances and the gate by statistics (both say so).
OTHER_PLATFORM ?= LFD_SIM_NUMERICS=native OPENBLAS_CORETYPE=Sandybridge
test-platform: $(STAMP)
	env $(OTHER_PLATFORM) $(MAKE) test GATE_DIR=build/gate-platform

# The main job: the quick suite (all cases and methods, 8 seeds, two difficulty levels and
# one generated layout) into results/quick.
bench: $(STAMP)
	$(LFD) bench --suite quick --out results/quick --resume

# The paper reproduction: full suite (50 seeds), optimiser, sf and unit studies, figures,
# the difficulty study, the LASA protocol, the README's gallery and benchmarks/REPORT.md.
# About 7.1 hours on 2 cores from scratch (the full sweep 1.5 h of it, the difficulty study
# 1.75 h; README, performance); resumes.
reproduce: $(STAMP)
	$(LFD) reproduce --out benchmarks/reproduction --figures benchmarks/report \
		--report benchmarks/REPORT.md --media benchmarks/media

# The README's gallery alone: one GIF per paper case, the criteria side by side (~1 min).
media: $(STAMP)
	$(LFD) media --out benchmarks/media

perf: $(STAMP)
	$(LFD) perf learning sim work --out benchmarks/results

# Regenerate benchmarks/baseline.json (after a deliberate change of behaviour).
baseline: $(STAMP)
	rm -rf build/baseline
	$(LFD) bench --suite quick --out build/baseline --no-figure-data
	$(LFD) baseline --results build/baseline --out benchmarks/baseline.json --suite quick

# The unit tests on CPython 3.12 (where that interpreter exists), in their own venv, same lock.
PYTHON312 ?= python3.12
test-py312:
	test -x .venv312/bin/python || PYENV_VERSION=3.12.1 $(PYTHON312) -m venv .venv312
	.venv312/bin/python -m pip install --quiet --upgrade pip
	.venv312/bin/python -m pip install --quiet -e '.[test]' -c $(LOCK)
	.venv312/bin/python -m pytest -q -n $(TEST_JOBS) --dist loadgroup

clean:
	rm -rf $(VENV) .venv312 build .pytest_cache .hypothesis
