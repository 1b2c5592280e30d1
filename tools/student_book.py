"""Write the source folder of the book's students' edition from the instructors' executed chapters.

    python tools/student_book.py _build/.jupyter_cache _build/student/src
    jupyter-book build _build/student/src --path-output _build/student     # (make book-student)

The students' edition has the instructors' pages with no solution: each chapter is its
source (``notebooks/NN_name.md``, read as myst-nb reads it) with the outputs of the run the
instructors' build cached for that code (Jupyter Book's execution cache, glued values
included; ``--no-outputs`` for a build with execution off), and the rules of the student
copies applied (:func:`mingle.students.student_book_notebook`): code solutions replaced by
``raise NotImplementedError``, the solution of an exercise answered in code cut, any other
folded as a "Self-check answer". Nothing runs again: the pages are built with execution off,
from those outputs, so the edition costs one Sphinx build.

The folder holds ``_config.yml`` (the book's, execution off, ``repository.path_to_book`` set to
:data:`STUDENT_DIR`), ``_toc.yml``, a link to ``book/`` and ``notebooks/NN_name.ipynb``. The
launch buttons open ``{path_to_book}/{page}.ipynb`` of the repository, so each chapter's Colab
button opens ``student/notebooks/NN_name.ipynb``: the committed student notebook that
``tools/reader_notebooks.py`` (``make notebooks``) writes. Files are rewritten only when they
change, so that a second build reads only the chapters that did.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from book_build import book_config  # noqa: E402

from mingle import readers  # noqa: E402
from mingle.students import ANSWERS, STUDENT_DIR, checked_in_myst, student_book_notebook  # noqa: E402

EDITION = "students' edition"


def chapters(root: Path = ROOT) -> list[str]:
    """The chapters' docnames ("notebooks/05_ctde") in the table of contents' order."""
    return [d for d in readers._toc_pages(root) if d.startswith("notebooks/") and (root / f"{d}.md").is_file()]


def executed_chapter(cache: Path | None, docname: str, root: Path = ROOT) -> dict:
    """``docname``'s source as a notebook with the outputs the execution cache ``cache`` holds for its code.

    ``cache`` None: without outputs. An error when the cache is missing, or has no run of the
    chapter's current code (the source changed since the instructors' build).
    """
    from myst_nb.core.read import read_myst_markdown_notebook

    source = root / f"{docname}.md"
    nb = read_myst_markdown_notebook(source.read_text(), path=source)
    seen: dict[str, int] = {}
    for cell in nb.cells:  # the reader numbers cells at random: stable ids keep the files unchanged
        cell["id"] = readers.cell_id(cell.cell_type, cell.source, seen)
    if cache is None:
        return json.loads(json.dumps(nb))
    from jupyter_cache import get_cache

    if not (cache / "global.db").is_file():
        raise FileNotFoundError(f"no execution cache at {cache}: build the instructors' edition first (make book)")
    try:
        _, merged = get_cache(cache).merge_match_into_notebook(nb)
    except KeyError:
        raise ValueError(
            f"{cache} has no run of {docname}.md as it is now: build the instructors' edition again (make book)"
        ) from None
    return json.loads(json.dumps(merged))


def student_config(executed: bool, root: Path = ROOT) -> dict:
    """The book's ``_config.yml`` for the students' edition: execution off, buttons on :data:`STUDENT_DIR`.

    ``executed``: the chapters carry outputs, so their glued numbers must resolve (the warning
    stays on); without outputs (an instructors' build with execution off) it is off, as there.
    """
    config = book_config("off", root)
    if executed:
        sphinx_config = config["sphinx"]["config"]
        sphinx_config["suppress_warnings"] = [w for w in sphinx_config["suppress_warnings"] if w != "mystnb.glue"]
    config["title"] = f"{config['title']} ({EDITION})"
    config["repository"]["path_to_book"] = STUDENT_DIR
    # the chapters' sources here are the notebooks; nothing else of the repository is in the folder
    config["exclude_patterns"] = [p for p in config["exclude_patterns"] if p != "notebooks/*.ipynb"]
    config["bibtex_bibfiles"] = [str(root / p) for p in config.get("bibtex_bibfiles", [])]
    return config


def _write(path: Path, text: str) -> bool:
    """Write ``text`` unless ``path`` already holds it (Sphinx rereads a file whose time changed)."""
    if path.is_file() and path.read_text() == text:
        return False
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return True


def _link(link: Path, target: Path) -> None:
    if link.is_symlink() and link.resolve() == target.resolve():
        return
    if link.is_symlink() or link.is_file():
        link.unlink()
    os.symlink(target, link, target_is_directory=target.is_dir())


def write_source(cache: Path | None, out: Path, answers: str = "fold", root: Path = ROOT) -> list[Path]:
    """Write the students' edition's source folder ``out`` (outputs from the execution cache ``cache``,
    None for none); returns the chapters it (re)wrote."""
    book = readers.book(root)
    titles = {label: t.title for label, t in book.index.targets.items() if t.kind == "exercise"}
    written, outputs = [], False
    for docname in chapters(root):
        nb = executed_chapter(cache, docname, root)
        outputs |= any(c.get("outputs") for c in nb["cells"] if c["cell_type"] == "code")
        checked = checked_in_myst(nb)
        student = student_book_notebook(nb, checked, titles, answers)
        if _write(out / f"{docname}.ipynb", json.dumps(student, indent=1, ensure_ascii=False) + "\n"):
            written.append(out / f"{docname}.ipynb")
    _write(out / "_config.yml", yaml.safe_dump(student_config(outputs, root), sort_keys=False))
    _write(out / "_toc.yml", (root / "_toc.yml").read_text())
    _link(out / "book", root / "book")
    return written


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cache", type=Path, help="the instructors' execution cache, e.g. _build/.jupyter_cache")
    parser.add_argument("out", type=Path, help="the source folder to write, e.g. _build/student/src")
    parser.add_argument("--answers", choices=ANSWERS, default="fold", help="conceptual answers folded (default) or cut")
    parser.add_argument(
        "--no-outputs", action="store_true", help="chapters without outputs (a build with execution off)"
    )
    args = parser.parse_args(argv)
    try:
        written = write_source(None if args.no_outputs else args.cache, args.out, args.answers)
    except (FileNotFoundError, ValueError) as err:
        print(f"student_book: {err}", file=sys.stderr)
        return 2
    print(f"students' edition source in {args.out}: {len(written)} chapter(s) rewritten")
    return 0


if __name__ == "__main__":
    sys.exit(main())
