"""Sphinx tweaks for the Mingle book (loaded through ``sphinx.local_extensions`` in ``_config.yml``).

* Exercises are numbered per chapter: the third exercise of ``notebooks/05_ctde`` is
  "Exercise 5.3", wherever it is shown (its caption, the "Solution to" title, ``{numref}``).
  The chapter number is the numeric prefix of the chapter's file name, so renumbering a
  chapter means renaming its file and nothing else. Pages without such a prefix keep
  Sphinx's own numbers.
* Each script appears once per page. Sphinx 7 adds an inline script registered after the
  builder started (sphinx-thebe's ``const THEBE_JS_URL = ...``) twice, once under the
  filename ``None`` and once under ``""``; the second copy throws "Identifier
  'THEBE_JS_URL' has already been declared" in every browser.
* The ``{result}`` role quotes one number from a shipped results file
  (``{result}`mappo_vs_ippo:comparison.sampled.difference:+.3f```, see
  :func:`mingle.judging.quote`), so a measured number in the prose is read from the file
  a benchmark script wrote, never typed; a path the file lacks fails the build.
* The executed notebook the page's download button offers (``_sources/<page>.ipynb``, copied
  there by the theme from ``jupyter_execute``) gets the reader notebooks' Markdown
  (:mod:`mingle.readers`): no MyST left, glued numbers filled in from its own outputs.
"""

from __future__ import annotations

import re
from pathlib import PurePosixPath
from typing import Any

CHAPTER = re.compile(r"^(\d+)_")
FIGTYPE = "exercise"


def chapter_number(docname: str) -> int | None:
    """The chapter number of a page, from its file name's numeric prefix ("notebooks/05_ctde" -> 5)."""
    m = CHAPTER.match(PurePosixPath(docname).name)
    return int(m.group(1)) if m else None


def per_chapter(fignumbers: dict[str, dict[str, dict[str, tuple[int, ...]]]]) -> list[str]:
    """Renumber every chapter's exercises (chapter, 1), (chapter, 2), ... in place, in page order.

    ``fignumbers`` is Sphinx's ``env.toc_fignumbers``: {docname: {figtype: {id: number}}},
    where the numbers Sphinx assigned run in reading order. Returns the docnames changed.
    """
    changed = []
    for docname, types in fignumbers.items():
        chapter, exercises = chapter_number(docname), types.get(FIGTYPE)
        if chapter is None or not exercises:
            continue
        in_order = sorted(exercises, key=lambda ident: exercises[ident])
        renumbered = {ident: (chapter, i) for i, ident in enumerate(in_order, start=1)}
        if renumbered != exercises:
            types[FIGTYPE] = renumbered
            changed.append(docname)
    return changed


def _renumber_exercises(app, env) -> list[str]:
    return per_chapter(env.toc_fignumbers)  # the pages to write again


def _asset_key(asset: Any) -> tuple:
    filename = getattr(asset, "filename", asset) or ""
    attributes = getattr(asset, "attributes", {})
    return (filename, getattr(asset, "priority", None), tuple(sorted((k, str(v)) for k, v in attributes.items())))


def unique_scripts(scripts: list) -> list:
    """``scripts`` without repeats, treating a filename of ``None`` and ``""`` alike (inline scripts)."""
    seen, out = set(), []
    for asset in scripts:
        key = _asset_key(asset)
        if key not in seen:
            seen.add(key)
            out.append(asset)
    return out


def _dedupe_scripts(app, pagename, templatename, context, doctree) -> None:
    if "script_files" in context:
        context["script_files"][:] = unique_scripts(context["script_files"])


def _readable_download(app, pagename, templatename, context, doctree) -> None:
    """Rewrite the downloadable executed notebook's Markdown cells as the reader notebooks have them."""
    source = context.get("ipynb_source")
    if not source or chapter_number(pagename) is None:
        return
    import json
    from pathlib import Path

    from mingle import readers

    path = Path(app.outdir) / "_sources" / source
    if not path.is_file():
        return
    nb = json.loads(path.read_text())
    if not readers.has_myst(nb):
        return
    ctx = readers.book(Path(app.srcdir)).context(pagename)
    ctx.glue = readers.glued_values(nb)
    nb["cells"] = readers.reader_cells(nb, ctx)
    path.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n")


def result_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """``{result}`<name>:<path>[:<format>]```: the number, as text; an error node if it is not there."""
    from docutils import nodes

    from mingle.judging import quote

    try:
        return [nodes.Text(quote(text))], []
    except ValueError as exc:
        message = inliner.reporter.error(str(exc), line=lineno)
        return [inliner.problematic(rawtext, rawtext, message)], [message]


def setup(app) -> dict[str, Any]:
    app.add_role("result", result_role)
    # after Sphinx's own toctree collector (priority 500) has assigned the book-wide numbers
    app.connect("env-get-updated", _renumber_exercises, priority=900)
    app.connect("html-page-context", _dedupe_scripts, priority=900)
    # after sphinx-book-theme's launch buttons (priority 501) have copied the notebook
    app.connect("html-page-context", _readable_download, priority=900)
    return {"version": "1", "parallel_read_safe": True, "parallel_write_safe": True}
