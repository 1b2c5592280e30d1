"""Write the reader notebooks, ``notebooks/NN_name.ipynb``, and the student notebooks from the chapters' sources.

``python tools/reader_notebooks.py`` (``make notebooks``)
    writes every ``notebooks/*.md`` as a notebook whose Markdown reads as the book does in
    Jupyter and Colab (numbers from the results files, exercises, solutions, references and
    citations as plain Markdown; see :mod:`mingle.readers`); code cells, their tags and
    metadata are kept as they are. The ``.md`` files are what authors edit; these notebooks
    are generated, never edited by hand. Then each one's student copy (solutions removed, the
    answers of conceptual exercises folded: :func:`mingle.students.student_notebook`) as
    ``student/notebooks/NN_name.ipynb``, what the Colab buttons of the students' edition of
    the book open (``make book-student``); committed, since Colab opens the repository's files.

``python tools/reader_notebooks.py --check``
    writes nothing and exits 1 if a committed notebook differs from what its source gives
    (``tests/test_reader_notebooks.py`` and ``tests/test_student_edition.py`` check the same).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mingle.readers import reader_from_source  # noqa: E402
from mingle.students import STUDENT_DIR, student_notebook  # noqa: E402


def render(source: Path, root: Path = ROOT) -> str:
    """The ``.ipynb`` text of one chapter source."""
    return nbformat.writes(reader_from_source(source, root)) + "\n"


def render_student(reader: str) -> str:
    """The ``.ipynb`` text of the student notebook of a reader notebook (its text, as :func:`render` gives it)."""
    nb = student_notebook(json.loads(reader))
    nb["metadata"]["mingle"] = {**nb["metadata"].get("mingle", {}), "edition": "students"}
    return nbformat.writes(nbformat.from_dict(nb)) + "\n"


def targets(source: Path, root: Path = ROOT) -> list[tuple[Path, str]]:
    """``(path, text)`` of what one chapter source gives: its reader notebook and its student notebook."""
    reader = render(source, root)
    return [
        (source.with_suffix(".ipynb"), reader),
        (root / STUDENT_DIR / "notebooks" / f"{source.stem}.ipynb", render_student(reader)),
    ]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sources", nargs="*", type=Path, help="chapter sources (default: notebooks/*.md)")
    parser.add_argument("--check", action="store_true", help="only report notebooks that are not current")
    args = parser.parse_args(argv)
    sources = args.sources or sorted((ROOT / "notebooks").glob("*.md"))
    stale = []
    for target, text in (pair for source in sources for pair in targets(source)):
        if target.is_file() and target.read_text() == text:
            continue
        if args.check:
            stale.append(target)
        else:
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(text)
            print(f"wrote {_shown(target)}")
    if stale:
        names = " ".join(_shown(p) for p in stale)
        print(f"not current (run `make notebooks`): {names}", file=sys.stderr)
        return 1
    return 0


def _shown(path: Path) -> str:
    return str(path.relative_to(ROOT) if path.is_relative_to(ROOT) else path)


if __name__ == "__main__":
    sys.exit(main())
