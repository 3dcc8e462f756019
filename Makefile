# Every target creates .venv on first use, so a fresh clone needs nothing installed by hand.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test lint bench clean screenshots

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev,bench]'
	touch $(STAMP)

# make run                        the default experiment (quick), report in runs/quick/default/report.md
# make run ARGS=experiment=letters one of the paper's experiments (accuracy, letters, obstacle)
run: $(STAMP)
	$(PY) -m pipeline stage=all $(ARGS)

test: $(STAMP)
	$(PY) -m pytest -q

# Style (ruff) and the architecture's import contracts (import-linter; [tool.importlinter] in pyproject.toml).
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .
	$(VENV)/bin/lint-imports

# Every benchmark, each printing its figures against their peer or target (about 15 minutes on 2 cores).
bench: $(STAMP)
	$(PY) bench/bench_lasa.py
	$(PY) bench/bench_read.py
	$(PY) bench/bench_growth.py
	$(PY) bench/bench_sim.py
	$(PY) bench/bench_speed.py
	$(PY) bench/bench_pipeline.py
	$(PY) bench/bench_own_demos.py

clean:
	rm -rf $(VENV) .pytest_cache

# Every tab of the quick, letters and obstacle runs' recordings in rerun's web viewer (headless Chromium:
# apt-get install chromium), as docs/figures/viewer_<experiment>_<tab>.png.
# Fails, after all three, when a tab is blank.
screenshots: $(STAMP)
	status=0; for e in quick letters obstacle; do \
	  $(PY) -m pipeline stage=all experiment=$$e && \
	  $(PY) -m pipeline.tools.viewer_screenshots runs/$$e/default/recording.rrd --out docs/figures --prefix viewer_$$e \
	  || status=1; done; exit $$status
