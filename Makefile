# Every target creates .venv and installs the package into it when missing:
# a fresh machine needs only Python 3.11 and make.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

export OMP_NUM_THREADS ?= 1
export MPLBACKEND ?= Agg

.PHONY: run test lint format sweep sweep-smoke reproduction atlas bench clean

$(STAMP): pyproject.toml
	@echo "installing armswing and its dependencies into $(VENV) (a minute or two; once)"
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/armswing-opt configs/swing_0.8.yaml --force

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/python -m pytest -q --durations=15 -n auto --dist loadfile

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

sweep: $(STAMP)
	$(BIN)/armswing-sweep configs/sweep_paper.yaml

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_solve.py

clean:
	rm -rf $(VENV) results .pytest_cache

sweep-smoke: $(STAMP)
	$(BIN)/armswing-sweep configs/sweep_smoke.yaml --force

# the shipped atlas of the default configuration (docs/atlas.md)
atlas: $(STAMP)
	$(BIN)/armswing-atlas configs/swing_0.8.yaml --modes swing held bound --out results/atlas --workers 2 --resume
	cp results/atlas/atlas.json armswing/gait/search/atlas.json

reproduction: $(STAMP)
	$(BIN)/armswing-sweep configs/sweep_paper.yaml --resume
	for s in epsilon kappa step; do $(BIN)/armswing-sweep configs/sensitivity_$$s.yaml --resume || exit 1; done
	$(BIN)/python scripts/make_reproduction.py --paper results/sweep_paper
	cp results/sweep_paper/summary.csv docs/data/sweep_paper.csv
	for s in epsilon kappa step; do cp results/sensitivity_$$s/summary.csv docs/data/sensitivity_$$s.csv; done
