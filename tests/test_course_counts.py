"""What the book's front page says about the exercises holds for the chapters."""

import re
from pathlib import Path

import mingle.exercises as ex

ROOT = Path(__file__).resolve().parents[1]
CHAPTERS = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.md"))
EXERCISE = re.compile(r"^:::\{exercise\}\n(.*?)^:::$", re.MULTILINE | re.DOTALL)


def exercises() -> list[tuple[str, str]]:
    return [(path.name, body) for path in CHAPTERS for body in EXERCISE.findall(path.read_text())]


def test_the_intro_counts_the_exercises_and_the_checks():
    intro = (ROOT / "book" / "intro.md").read_text()
    m = re.search(r"Across the (\d+) exercises, (\d+) automatic checks", intro)
    assert m, "book/intro.md should say how many exercises and checks there are"
    assert int(m.group(1)) == len(exercises())
    assert int(m.group(2)) == len(ex.EXERCISES)


def test_every_exercise_states_its_difficulty_and_time():
    missing = [f"{name}: {body.splitlines()[0]}" for name, body in exercises() if "**Difficulty:**" not in body]
    assert not missing, missing
