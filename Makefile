# Two commands set everything up on a fresh machine:
#   make book   build the Jupyter Book (runs every chapter; MINGLE_FAST=1 for a quick build)
#   make test   lint, format check, unit tests, every chapter and its student copy under nbval,
#               and a strict (-W -n) build of the book's structure
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
BIN    := $(VENV)/bin
JB_FLAGS := -W -n --keep-going

.PHONY: book test lint unit nbval students book-check notebooks demo bench clean

$(VENV)/.installed: pyproject.toml requirements-ci.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# torch first and pinned: an unpinned torch would pull a multi-GB CUDA build
	$(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -r requirements-ci.txt
	$(PY) -m pip install -q --no-deps -e .
	touch $@

book: $(VENV)/.installed
	MINGLE_STATIC=1 $(BIN)/jupyter-book build . $(JB_FLAGS)
	@echo "open _build/html/index.html"

lint: $(VENV)/.installed
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

unit: $(VENV)/.installed
	$(PY) -m pytest

# the instructor's chapters: every check must pass (strict)
nbval: $(VENV)/.installed
	MINGLE_FAST=1 MINGLE_STATIC=1 MINGLE_STRICT_CHECKS=1 $(PY) -m pytest -p no:cacheprovider --nbval-lax notebooks/*.ipynb

# student copies must run through, their checks reporting "not implemented yet"
students: $(VENV)/.installed
	rm -rf _build/students
	$(PY) -m mingle student-copies _build/students
	MINGLE_FAST=1 MINGLE_STATIC=1 $(PY) -m pytest -p no:cacheprovider --nbval-lax _build/students/*.ipynb

# the book's structure, references and bibliography, without executing the chapters
book-check: $(VENV)/.installed
	mkdir -p _build
	$(PY) -c "import yaml; c = yaml.safe_load(open('_config.yml')); c['execute']['execute_notebooks'] = 'off'; \
	yaml.safe_dump(c, open('_build/_config_check.yml', 'w'))"
	$(BIN)/jupyter-book build . --config _build/_config_check.yml --path-output _build/check $(JB_FLAGS)

test: lint unit nbval students book-check

# re-pair every chapter's .ipynb with its MyST text source after editing the .md
notebooks: $(VENV)/.installed
	$(BIN)/jupytext --sync notebooks/*.md

demo: $(VENV)/.installed
	$(PY) -m mingle demo --layout doors --n-agents 4 --out runs/demo

bench: $(VENV)/.installed
	$(PY) benchmarks/throughput.py

clean:
	rm -rf runs _build .pytest_cache .ruff_cache
