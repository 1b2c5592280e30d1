# Two commands set everything up on a fresh machine:
#   make book   build the Jupyter Book (runs the chapters that changed since the last build,
#               every chapter after a change to the kit; MINGLE_FAST=1 for a quick build)
#   make test   lint, format check, unit tests, every chapter and its student copy under nbval,
#               and a strict (-W -n) build of the book's structure
# and a few more:
#   make book-fresh    the book with every chapter run again (CI, releases)
#   make book-student  the students' edition: no solutions, Colab buttons on student/notebooks/
#   make browser-test  both editions, rendered, in headless Chromium (see tools/browser_test.py)
#   make colab-check   every chapter with the newest torch pip installs here (tools/colab_check.sh)
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
BIN    := $(VENV)/bin
JB_FLAGS := -W -n --keep-going
TORCH_INDEX ?= https://download.pytorch.org/whl/cpu

.PHONY: book book-fresh book-student test lint unit nbval students book-check browser-test browser-test-instructors \
	browser-test-student colab-check notebooks demo bench clean

$(VENV)/.installed: pyproject.toml requirements-ci.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	# torch first and pinned, from PyTorch's CPU index where it answers: on Linux the default
	# index serves the multi-GB CUDA build. Where that index is unreachable, the default one.
	$(PY) -m pip install -q torch==2.13.0 --index-url $(TORCH_INDEX) --retries 0 --timeout 20 \
		|| $(PY) -m pip install -q torch==2.13.0
	$(PY) -m pip install -q -r requirements-ci.txt
	$(PY) -m pip install -q --no-deps -e .
	touch $@

# Jupyter Book's execution cache (_build/.jupyter_cache) re-runs a chapter when its code
# changes; tools/book_build.py clears it when anything else the outputs depend on changed
# (mingle/, the configs, the pins, MINGLE_FAST), so that every chapter runs again.
# The chapters' kernels must not inherit MPLBACKEND (CI and the Dockerfile set Agg): with
# it, no figure reaches the pages. BUILD_ENV drops it for the builds that run chapters.
BUILD_ENV := env -u MPLBACKEND
book: $(VENV)/.installed
	MINGLE_STATIC=1 $(PY) tools/book_build.py invalidate _build
	$(BUILD_ENV) MINGLE_STATIC=1 $(BIN)/jupyter-book build . $(JB_FLAGS)
	@echo "open _build/html/index.html"

# The students' edition, for a class: the same pages without solutions (a conceptual exercise's
# answer folded as a self-check answer), Colab buttons opening student/notebooks/ (committed,
# written by `make notebooks`). Made with the outputs `make book` cached (_build/.jupyter_cache),
# so nothing runs again: tools/student_book.py writes its source folder, then one Sphinx build.
book-student: book
	$(PY) tools/student_book.py _build/.jupyter_cache _build/student/src
	$(BIN)/jupyter-book build _build/student/src --path-output _build/student $(JB_FLAGS)
	@echo "open _build/student/_build/html/index.html"

book-fresh: $(VENV)/.installed
	rm -rf _build/.jupyter_cache _build/.doctrees _build/jupyter_execute _build/html _build/.kit-fingerprint
	$(MAKE) book

lint: $(VENV)/.installed
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

unit: $(VENV)/.installed
	$(PY) -m pytest
	$(PY) -m pytest -p no:cacheprovider --doctest-modules mingle -q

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
	$(PY) tools/book_build.py config --execute off --out _build/_config_check.yml
	$(BIN)/jupyter-book build . --config _build/_config_check.yml --path-output _build/check $(JB_FLAGS)

# The rendered book in headless Chromium (/usr/bin/chromium, Debian's `chromium` package;
# set CHROMIUM to use another): console errors, images, math, links, launch buttons,
# solutions (folded; none in the students' edition), dropdowns, search; screenshots in
# _build/screenshots and _build/screenshots-student. The chapters run in fast mode, cached
# between runs; BROWSER_EXECUTE=off checks the pages without their outputs. The students'
# edition is made with the outputs the instructors' build cached (nothing runs twice).
BROWSER_EXECUTE ?= cache
BROWSER_FIGURES = $(if $(filter off,$(BROWSER_EXECUTE)),,--expect-figures)
browser-test: browser-test-instructors browser-test-student

browser-test-instructors: $(VENV)/.installed
	$(PY) tools/book_build.py config --execute $(BROWSER_EXECUTE) --out _build/_config_browser.yml
	MINGLE_FAST=1 MINGLE_STATIC=1 $(PY) tools/book_build.py invalidate _build/browser/_build
	$(BUILD_ENV) MINGLE_FAST=1 MINGLE_STATIC=1 $(BIN)/jupyter-book build . --config _build/_config_browser.yml \
		--path-output _build/browser $(JB_FLAGS)
	$(PY) tools/browser_test.py _build/browser/_build/html --screenshots _build/screenshots $(BROWSER_FIGURES)

# after browser-test-instructors, whose cached outputs it reuses
browser-test-student: $(VENV)/.installed
	$(PY) tools/student_book.py _build/browser/_build/.jupyter_cache _build/browser-student/src \
		$(if $(filter off,$(BROWSER_EXECUTE)),--no-outputs)
	$(BIN)/jupyter-book build _build/browser-student/src --path-output _build/browser-student $(JB_FLAGS)
	$(PY) tools/browser_test.py _build/browser-student/_build/html --edition students \
		--config _build/browser-student/src/_config.yml --screenshots _build/screenshots-student $(BROWSER_FIGURES)

# The Colab path against the newest torch this machine installs (several GB; a release check,
# not CI): tools/colab_check.sh. COLAB_TORCH=torch==X.Y.Z picks a release.
colab-check:
	COLAB_TORCH="$(COLAB_TORCH)" tools/colab_check.sh

test: lint unit nbval students book-check

# write every chapter's reader notebook (.ipynb: what Jupyter and Colab open) from its MyST
# source (.md, what authors edit) after editing the .md, and its student notebook
# (student/notebooks/, what the students' edition opens): tools/reader_notebooks.py
notebooks: $(VENV)/.installed
	$(PY) tools/reader_notebooks.py

demo: $(VENV)/.installed
	$(PY) -m mingle demo --layout doors --n-agents 4 --out runs/demo

bench: $(VENV)/.installed
	$(PY) benchmarks/throughput.py

clean:
	rm -rf runs _build .pytest_cache .ruff_cache

# Release check of the grader (not CI: CI re-checks the same answers without running the
# notebooks, tests/test_grading_recheck.py): every chapter and its student copy run in full and
# graded; every exercise must pass on the first, be "not implemented" on the second.
.PHONY: grade-check
grade-check: $(VENV)/.installed
	$(PY) tools/grade_check.py
