"""Write ``book/compute_table.md``: what each shipped comparison cost per run, from its results file.

The instructors' page includes it; ``tests/test_compare.py`` fails when it is out of date.

    python tools/compute_table.py
"""

from __future__ import annotations

from pathlib import Path

from mingle.judging import compute_table

OUT = Path(__file__).resolve().parents[1] / "book" / "compute_table.md"
HEADER = (
    "<!-- written by tools/compute_table.py from mingle/results/*.json: do not edit -->\n\n"
    "Each row is one arm of a comparison the kit ships, with the command that reproduces it. Minutes are wall\n"
    "time per run on the machine the file records (2 CPU cores, one torch thread per training unless the\n"
    "command says otherwise); the slowest seeds shared the cores with other work (each file's `conditions`),\n"
    "so the fastest seed is the better guide to a run alone.\n\n"
)


def render() -> str:
    return HEADER + compute_table() + "\n"


if __name__ == "__main__":
    OUT.write_text(render())
    print(f"wrote {OUT}")
