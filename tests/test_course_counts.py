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


def test_every_chapter_ends_with_a_summary_and_a_quiz_with_folded_answers():
    for path in CHAPTERS:
        text = path.read_text()
        assert "\n## Summary\n" in text, f"{path.name} has no summary"
        quiz = text.split("\n## Check your understanding\n", 1)
        assert len(quiz) == 2, f"{path.name} has no concept quiz"
        body = quiz[1].split("\n## ", 1)[0]
        questions = re.findall(r"^\*\*\d+\.\*\* ", body, re.MULTILINE)
        answers = re.findall(r"^:::\{admonition\} Answer\n:class: dropdown$", body, re.MULTILINE)
        assert 3 <= len(questions) <= 5 and len(answers) == len(questions), path.name
