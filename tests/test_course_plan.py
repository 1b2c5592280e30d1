"""The time per chapter follows one rule, and the course plan adds up (tools/course_plan.py)."""

import importlib.util
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("course_plan", ROOT / "tools" / "course_plan.py")
tool = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tool)


def test_the_time_lines_and_the_instructors_tables_are_current():
    stale = [str(p.relative_to(ROOT)) for p, text in tool.updated().items() if p.read_text() != text]
    assert not stale, f"run `python tools/course_plan.py`: {stale}"


def test_every_lab_fits_its_two_hours():
    limit = yaml.safe_load(tool.PLAN.read_text())["lab_minutes"]
    for row in tool.plan_rows():
        assert sum(row["lab"].values()) <= limit, f"week {row['week']}: {sum(row['lab'].values())} min > {limit}"


def test_every_exercise_of_chapters_0_to_10_is_assigned_once():
    rows = tool.plan_rows()
    seen = [label for r in rows for label in [*r["lab"], *r["homework"]]]
    assert len(seen) == len(set(seen)), "an exercise is assigned twice"
    wanted = {label for ch in tool.chapters() if ch["number"] <= 10 for label in ch["exercises"]}
    assert wanted <= set(seen), sorted(wanted - set(seen))


def test_reading_time_counts_prose_not_code():
    prose = "word " * 300  # 2 minutes at 150 words a minute, rounded up to 5
    code = "\n```python\n" + "x = 1\n" * 1000 + "```\n"
    assert tool.reading_minutes(prose) == 5
    assert tool.reading_minutes(prose + code) == 5
    assert tool.reading_minutes("word " * 1600) == 15


def test_an_exercise_without_a_stated_time_is_an_error():
    import pytest

    with pytest.raises(ValueError, match="stated time"):
        tool.exercises(":::{exercise}\n:label: x\nDo it.\n:::\n")
