# Jupyter Book configuration (the book and its chapters are built from here).
title: Mingle
author: The Mingle authors
only_build_toc_files: true
execute:
  execute_notebooks: "off"
