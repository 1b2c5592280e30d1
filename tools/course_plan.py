"""The time each chapter takes, by one rule, and the course plan that adds up.

Reading: the chapter's prose (its Markdown, without code) at ``WORDS_PER_MINUTE``, rounded up to
5 minutes; the cells' own run time comes on top and is not yet measured chapter by chapter
(the whole book's full-budget run is in ``mingle/results/book_build.json``). Exercises: the sum
of the times the chapter's exercises state ("about N min"). Writes each chapter's ``**Time:**``
line and, in ``book/instructors.md``, the blocks ``<!-- course: times -->`` and
``<!-- course: plan -->`` (from ``book/course_plan.yml``)::

    python tools/course_plan.py            # rewrite them
    python tools/course_plan.py --check    # exit 1 when one is stale
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.md"))
INSTRUCTORS = ROOT / "book" / "instructors.md"
PLAN = ROOT / "book" / "course_plan.yml"
WORDS_PER_MINUTE = 150  # technical prose read with care
EXERCISE = re.compile(r"^:::\{exercise\}\n(.*?)^:::$", re.MULTILINE | re.DOTALL)
BLOCK = re.compile(r"(<!-- course: (\w+) -->\n)(.*?)(<!-- /course -->)", re.DOTALL)
TIME_LINE = re.compile(r"^\*\*Time:\*\*[^\n]*$", re.MULTILINE)


def exercises(text: str) -> dict[str, int]:
    """Each exercise's label and stated minutes."""
    out = {}
    for body in EXERCISE.findall(text):
        label = re.search(r"^:label: (\S+)$", body, re.MULTILINE)
        minutes = re.search(r"about (\d+) min", body)
        if not label or not minutes:
            raise ValueError(f"an exercise without a label or a stated time: {body.splitlines()[:2]}")
        out[label.group(1)] = int(minutes.group(1))
    return out


def reading_minutes(text: str) -> int:
    """The prose's words at WORDS_PER_MINUTE, rounded up to 5 minutes (front matter and code left out)."""
    body = text.split("\n---\n", 1)[1] if text.startswith("---") else text
    prose = re.sub(r"```.*?```", " ", body, flags=re.DOTALL)
    words = len(re.findall(r"[A-Za-z]+", prose))
    return 5 * math.ceil(words / WORDS_PER_MINUTE / 5)


def chapters() -> list[dict]:
    out = []
    for path in CHAPTERS:
        text = path.read_text()
        ex = exercises(text)
        out.append({"path": path, "number": int(path.name[:2]), "reading": reading_minutes(text), "exercises": ex})
    return out


def time_line(ch: dict) -> str:
    return (
        f"**Time:** about {ch['reading']} minutes of reading, plus the time its cells take to run, and "
        f"about {sum(ch['exercises'].values())} minutes for its {len(ch['exercises'])} exercises."
    )


def assigned(items: list[str], by_chapter: dict[int, dict]) -> dict[str, int]:
    """Exercise label -> minutes for a list of labels and ``chN`` (all of chapter N)."""
    out = {}
    for item in items:
        m = re.fullmatch(r"ch(\d+)", item)
        if m:
            out.update(by_chapter[int(m.group(1))]["exercises"])
        else:
            chapter = int(re.match(r"ch(\d+)-", item).group(1))
            out[item] = by_chapter[chapter]["exercises"][item]
    return out


def plan_rows() -> list[dict]:
    plan = yaml.safe_load(PLAN.read_text())
    by_chapter = {ch["number"]: ch for ch in chapters()}
    rows = []
    for i, week in enumerate(plan["weeks"], start=1):
        lab = assigned(week.get("lab", []), by_chapter)
        extra = assigned(week.get("homework_exercises", []), by_chapter)
        rows.append(
            {"week": i, "lecture": week["lecture"], "lab": lab, "homework": extra, "text": week.get("homework", "")}
        )
    return rows


def numbers() -> dict[str, str]:
    """Exercise label -> its number in the book ("8.2": chapter 8's second, by position)."""
    return {label: f"{ch['number']}.{k}" for ch in chapters() for k, label in enumerate(ch["exercises"], start=1)}


def _names(items: dict[str, int], shown: dict[str, str]) -> str:
    return ", ".join(shown[k] for k in items)


def render(name: str) -> str:
    if name == "times":
        lines = ["| chapter | reading | exercises |", "| --- | ---: | ---: |"]
        for ch in chapters():
            ex = ch["exercises"]
            lines.append(
                f"| {{doc}}`/notebooks/{ch['path'].stem}` | {ch['reading']} min | {sum(ex.values())} min ({len(ex)}) |"
            )
        return "\n".join(lines)
    if name == "plan":
        lab_minutes = yaml.safe_load(PLAN.read_text())["lab_minutes"]
        lines = [f"| week | lecture | lab ({lab_minutes} min) | homework |", "| --- | --- | --- | --- |"]
        shown = numbers()  # read the chapters once, not once per row
        for r in plan_rows():
            lab = f"exercises {_names(r['lab'], shown)} ({sum(r['lab'].values())} min)" if r["lab"] else "project work"
            extra = f"exercises {_names(r['homework'], shown)}" if r["homework"] else ""
            home = "; ".join(x for x in (extra, r["text"]) if x)
            lines.append(f"| {r['week']} | {r['lecture']} | {lab} | {home} |")
        return "\n".join(lines)
    raise ValueError(f"no course block called {name!r}; known: times, plan")


def updated() -> dict[Path, str]:
    """Every file this tool writes, with the text it should hold now."""
    out = {}
    for ch in chapters():
        text = ch["path"].read_text()
        out[ch["path"]] = TIME_LINE.sub(time_line(ch), text, count=1)
    text = INSTRUCTORS.read_text()
    out[INSTRUCTORS] = BLOCK.sub(lambda m: f"{m.group(1)}{render(m.group(2))}\n{m.group(4)}", text)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true")
    args = parser.parse_args(argv)
    stale = [p for p, text in updated().items() if p.read_text() != text]
    if args.check:
        for p in stale:
            print(f"{p.relative_to(ROOT)} is out of date: run `python tools/course_plan.py`")
        return 1 if stale else 0
    for p, text in updated().items():
        if p in stale:
            p.write_text(text)
    print(f"rewrote {len(stale)} file(s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
