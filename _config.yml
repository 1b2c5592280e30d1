# Jupyter Book 1 configuration for the Mingle book.
title: "Mingle: cooperative multi-robot RL"
author: The Mingle authors
copyright: "2026"
logo: ""
only_build_toc_files: true
# The book is built from the chapters' MyST sources (notebooks/*.md); notebooks/*.ipynb are the
# reader notebooks written from them (`make notebooks`), which the Colab buttons open.
exclude_patterns: [".venv/*", "_build/*", "runs/*", "notebooks/*.ipynb", "**/.ipynb_checkpoints", "**/.pytest_cache", ".pytest_cache/*", "README.md", "tests/*", "benchmarks/*", "mingle/*", "book/compute_table.md"]

# The one place the repository's address is set: the launch buttons read it, and a
# test checks that every chapter's Colab install cell uses it. A launch button opens
# {path_to_book}/{page}.ipynb: notebooks/NN_name.ipynb here; the students' edition
# (make book-student, tools/student_book.py) sets path_to_book to `student`, so that its
# buttons open the student notebooks, student/notebooks/NN_name.ipynb.
repository:
  url: https://github.com/mingle-rl/mingle
  branch: main
  path_to_book: ""

launch_buttons:
  colab_url: https://colab.research.google.com
  notebook_interface: classic

html:
  use_repository_button: true
  use_issues_button: false

execute:
  # `make book` runs only the chapters whose source changed since the last build, and every
  # chapter after a change to the kit (the Makefile clears the cache); `make book-fresh`
  # runs them all. MINGLE_FAST=1 shrinks every training budget for a quick build.
  execute_notebooks: cache
  timeout: 1200
  allow_errors: false

parse:
  myst_enable_extensions: [colon_fence, dollarmath, amsmath, deflist]

bibtex_bibfiles:
  - book/references.bib

sphinx:
  extra_extensions:
    - sphinx_exercise
    - sphinx-mathjax-offline   # MathJax served from the site itself: math renders offline
  local_extensions:
    mingle_book: book/_ext     # exercises numbered per chapter (Exercise 5.1), scripts once per page
  config:
    # the theme's colour mode on a first visit (unset, the theme logs a console error on every first page)
    html_context: {default_mode: auto}
    bibtex_reference_style: author_year
    html_show_copyright: false
    nb_merge_streams: true
    suppress_warnings: ["mystnb.unknown_mime_type"]
