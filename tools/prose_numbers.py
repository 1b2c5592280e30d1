"""Measured-looking numbers typed into the book's prose and the README.

Every measured number a reader sees must come from a results file a benchmark wrote (the
``{result}`` role in the book, the generated tables in the README) or from the chapter's own
cells (myst-nb's ``{glue:text}``). This finds the rest: in the prose of ``notebooks/*.md``,
``book/*.md`` and ``README.md`` (code, maths, roles and generated blocks removed), each number
with two or more decimals, each percentage and each duration (``186 s``, ``27 min``,
``3.5 hours``). The ones that are not measurements (the Burger's 0.22 m/s, the 0.1 s control
period, a t quantile) are listed with their source in ``book/numbers.yml``; a test fails on
any other, and on an allow-list entry no page uses any more::

    python tools/prose_numbers.py          # list every number not in the allow-list
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
ALLOW_LIST = ROOT / "book" / "numbers.yml"
GENERATED = re.compile(r"<!-- results: [\w-]+ -->.*?<!-- /results -->", re.DOTALL)  # README blocks
COURSE = re.compile(r"<!-- course: \w+ -->.*?<!-- /course -->", re.DOTALL)  # tools/course_plan.py writes them
_REMOVE = [
    re.compile(r"\A---\n.*?\n---\n", re.DOTALL),  # jupytext front matter
    re.compile(r"^(```+|~~~+)[^\n]*\n.*?^\1[ \t]*$", re.DOTALL | re.MULTILINE),  # code cells and fences
    re.compile(r"\$\$.*?\$\$", re.DOTALL),  # display maths
    re.compile(r"\{[\w:-]+\}`[^`]*`"),  # roles: {result}`...`, {glue:text}`...`, {cite}`...`
    re.compile(r"``[^`]*``|`[^`\n]*`"),  # inline code
    re.compile(r"(?<![\\$])\$(?!\$)[^$]+?\$"),  # inline maths (may wrap a line)
    re.compile(r"\]\([^)]*\)"),  # link targets
    re.compile(r"https?://\S+"),
    re.compile(r"^\*\*Time:\*\*[^\n]*$", re.MULTILINE),  # a chapter's time estimate
    re.compile(r"^\*\*Difficulty:\*\*[^\n]*$", re.MULTILINE),  # an exercise's difficulty and time
    re.compile(r"^:\w[\w-]*:.*$", re.MULTILINE),  # directive options
    re.compile(r"<!--.*?-->", re.DOTALL),
]
UNIT = r"(?:\s?(?:%|m/s|rad/s|m|s|seconds|min|minutes|h|hours|frames/s|M|k))?"
NUMBER = re.compile(
    rf"(?<![\w.\-/−])(?:\d[\d,]*\.\d+|\d[\d,]*)(?:\s?[–-]\s?(?:\d[\d,]*\.\d+|\d[\d,]*))?{UNIT}(?![\w.]\d)(?!\w)"
)
DURATION = re.compile(r"\s?(?:s|seconds|min|minutes|h|hours)$")


@dataclass(frozen=True)
class Hit:
    path: str
    line: int
    text: str  # the number with its unit, e.g. "186 s", "0.74", "98.5%"


def prose(text: str, readme: bool = False) -> str:
    """``text`` with everything that is not prose blanked out (line numbers are kept)."""

    def blank(m: re.Match) -> str:
        return re.sub(r"[^\n]", " ", m.group(0))

    if readme:
        text = GENERATED.sub(blank, text)
    text = COURSE.sub(blank, text)
    for pattern in _REMOVE:
        text = pattern.sub(blank, text)
    return text


def measured_looking(token: str) -> bool:
    """Two or more decimals, a percentage, or a duration."""
    number = re.match(r"[\d,]*\.?\d*", token).group(0)
    decimals = len(number.split(".")[1]) if "." in number else 0
    return decimals >= 2 or token.endswith("%") or bool(DURATION.search(token))


def hits(path: Path, root: Path = ROOT) -> list[Hit]:
    """Every measured-looking number in the prose of one file."""
    text = prose(path.read_text(), readme=path.name == "README.md" or path == root / "book" / "results.md")
    out = []
    for i, line in enumerate(text.splitlines(), start=1):
        for m in NUMBER.finditer(line):
            token = m.group(0).strip()
            if measured_looking(token):
                out.append(Hit(str(path.relative_to(root)), i, token))
    return out


def pages(root: Path = ROOT) -> list[Path]:
    """The files whose prose readers see: the chapters' sources, the book's pages, the README."""
    generated = {root / "book" / "compute_table.md"}  # tools/compute_table.py writes it from the results files
    book = [p for p in sorted(root.glob("book/*.md")) if p not in generated]
    return sorted(root.glob("notebooks/*.md")) + book + [root / "README.md"]


def allow_list(path: Path = ALLOW_LIST) -> dict[str, str]:
    """``{number as written: where it comes from}``; a missing source is a ``ValueError``."""
    entries = yaml.safe_load(path.read_text()) or []
    out = {}
    for entry in entries:
        if not isinstance(entry, dict) or not entry.get("number") or not entry.get("source"):
            raise ValueError(f"{path}: every entry needs a 'number' and a 'source', got {entry!r}")
        out[str(entry["number"])] = str(entry["source"])
    return out


def unexplained(root: Path = ROOT) -> tuple[list[Hit], list[str]]:
    """The numbers not in the allow-list, and the allow-list entries no page uses."""
    allowed = allow_list(root / "book" / "numbers.yml")
    found = [h for p in pages(root) for h in hits(p, root)]
    return [h for h in found if h.text not in allowed], sorted(set(allowed) - {h.text for h in found})


if __name__ == "__main__":
    missing, unused = unexplained()
    for h in missing:
        print(f"{h.path}:{h.line}: {h.text}")
    for number in unused:
        print(f"book/numbers.yml: {number!r} is used nowhere")
    sys.exit(1 if missing or unused else 0)
