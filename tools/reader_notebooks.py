"""Write the reader notebooks, ``notebooks/NN_name.ipynb``, from the chapters' MyST sources.

``python tools/reader_notebooks.py`` (``make notebooks``)
    writes every ``notebooks/*.md`` as a notebook whose Markdown reads as the book does in
    Jupyter and Colab (numbers from the results files, exercises, solutions, references and
    citations as plain Markdown; see :mod:`mingle.readers`); code cells, their tags and
    metadata are kept as they are. The ``.md`` files are what authors edit; these notebooks
    are generated, never edited by hand.

``python tools/reader_notebooks.py --check``
    writes nothing and exits 1 if a committed notebook differs from what its source gives
    (``tests/test_reader_notebooks.py`` checks the same).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mingle.readers import reader_from_source  # noqa: E402


def render(source: Path, root: Path = ROOT) -> str:
    """The ``.ipynb`` text of one chapter source."""
    return nbformat.writes(reader_from_source(source, root)) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("sources", nargs="*", type=Path, help="chapter sources (default: notebooks/*.md)")
    parser.add_argument("--check", action="store_true", help="only report notebooks that are not current")
    args = parser.parse_args(argv)
    sources = args.sources or sorted((ROOT / "notebooks").glob("*.md"))
    stale = []
    for source in sources:
        target, text = source.with_suffix(".ipynb"), render(source)
        if target.is_file() and target.read_text() == text:
            continue
        if args.check:
            stale.append(target)
        else:
            target.write_text(text)
            print(f"wrote {target.relative_to(ROOT) if target.is_relative_to(ROOT) else target}")
    if stale:
        names = " ".join(str(p.name) for p in stale)
        print(f"not current (run `make notebooks`): {names}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
