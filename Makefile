# Symbiont: `make run` and `make test` are all a new user needs.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: browser run test soak fuzz lint bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,fd,web]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/symbiont plan examples/cranfield
	$(BIN)/symbiont run examples/cranfield --approve --gantt runs/cranfield-gantt.png --report runs/cranfield-report.json

test: $(STAMP) browser
	$(BIN)/python -m pytest -q -n auto

# The browser tests drive Debian's chromium (never a browser build of Playwright's): as root,
# install it when missing; otherwise those tests skip and say why.
browser:
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo 'installing chromium for the browser tests (apt-get)'; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) \
	      >/dev/null 2>&1 || echo 'chromium could not be installed: the browser tests will skip'; \
	  else echo 'chromium is not installed and this is not root: the browser tests will skip'; fi; }

soak: $(STAMP)
	$(BIN)/python benchmarks/soak.py
	SYMBIONT_FAULT_FREE_RUNS=500 $(BIN)/python -m pytest -q tests/execution/test_monitored_runs.py \
		-k no_false_alarm
	$(BIN)/python benchmarks/journal_soak.py

# differential planner tests at scale (issue 9): 20,000 report jobs, 300 imported PDDL tasks,
# 200 through Fast Downward; then 10,000 mutated inputs through every command (issue 15):
# figures in benchmarks/README.md
fuzz: $(STAMP)
	SYMBIONT_DIFFERENTIAL_EXAMPLES=20000 SYMBIONT_DIFFERENTIAL_PDDL=300 \
	SYMBIONT_DIFFERENTIAL_FD=100 $(BIN)/python -m pytest -q tests/planning/test_differential.py
	$(BIN)/python tests/fuzz/fuzzer.py --cases 10000 --seed 15 --jobs 2 \
		--failures runs/fuzz-failures --json benchmarks/results/fuzz.json

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy

bench: $(STAMP)
	$(BIN)/python benchmarks/cranfield_n.py
	$(BIN)/python benchmarks/allocator.py
	$(BIN)/python benchmarks/run_cranfield.py
	$(BIN)/python benchmarks/planners.py
	$(BIN)/python benchmarks/monitoring.py
	$(BIN)/python benchmarks/recovery.py
	$(BIN)/python benchmarks/startup.py
	$(BIN)/python benchmarks/emt_scaling.py
	$(BIN)/python benchmarks/learning.py
	$(BIN)/python benchmarks/plan_quality.py

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
