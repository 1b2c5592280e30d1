"""Student copies keep the answers of conceptual exercises as closed self-check toggles, cut
the prose of exercises answered in code, and cut everything on the instructor's switch."""

import json
import re
from pathlib import Path

import pytest

from mingle.__main__ import main
from mingle.students import checked_exercises, student_notebook, write_student_copies

ROOT = Path(__file__).resolve().parents[1]
CHECKED_PROSE = "The loop adds one to the input."
UNCHECKED_PROSE = "The variance halves: $\\mathrm{Var}(\\bar x) = \\sigma^2 / n$ with $n = 2$."


def _md(source: str) -> dict:
    return {"cell_type": "markdown", "source": source, "metadata": {}}


def _notebook() -> dict:
    """Chapter 9 in miniature: ch9-ex1 is answered in code, ch9-ex2 in words."""
    code = {
        "cell_type": "code",
        "source": ["def f(x):\n", "    # BEGIN SOLUTION\n", "    return x + 1\n", "    # END SOLUTION\n"],
        "metadata": {"tags": ["hide-input"]},
        "outputs": [],
        "execution_count": None,
    }
    check = {**code, "source": 'f = mingle.exercises.check("f", f)', "metadata": {}}
    return {
        "cells": [
            _md(":::{exercise}\n:label: ch9-ex1\n**Difficulty:** ★☆☆ · about 5 min\n\nWrite `f`.\n:::"),
            code,
            check,
            _md(f":::{{solution}} ch9-ex1\n:class: dropdown\n{CHECKED_PROSE}\n:::"),
            _md(
                "Before.\n\n:::{exercise}\n:label: ch9-ex2\nWhat happens to the variance?\n:::\n\n"
                f":::{{solution}} ch9-ex2\n:class: dropdown\n:label: ch9-sol2\n{UNCHECKED_PROSE}\n\n"
                "A second paragraph.\n:::\nAfter."
            ),
        ],
        "metadata": {},
        "nbformat": 4,
        "nbformat_minor": 5,
    }


def _sources(nb: dict) -> list[str]:
    return ["".join(c["source"]) if isinstance(c["source"], list) else c["source"] for c in nb["cells"]]


def _folded(text: str) -> dict[str, str]:
    """Exercise ("Exercise 9.2") -> body of every self-check toggle in ``text``."""
    pattern = r"<details>\n<summary>Self-check answer \(([^)]+)\)</summary>\n\n(.*?)\n\n</details>"
    return dict(re.findall(pattern, text, re.DOTALL))


def test_checked_exercises_are_those_followed_by_a_code_solution():
    assert checked_exercises(_notebook()) == {"ch9-ex1"}


def test_fold_keeps_conceptual_answers_closed_and_cuts_checked_prose():
    nb = _notebook()
    out = student_notebook(nb, answers="fold")
    text = "\n".join(_sources(out))
    assert CHECKED_PROSE not in text, "the prose of a checked exercise gives its code away"
    assert "{solution}" not in text and ":class: dropdown" not in text and "ch9-sol2" not in text
    assert _folded(text) == {"Exercise 2": f"{UNCHECKED_PROSE}\n\nA second paragraph."}, "numbered in the notebook"
    named = "\n".join(_sources(student_notebook(nb, answers="fold", name="09_tiny.ipynb")))
    assert set(_folded(named)) == {"Exercise 9.2"}, "numbered in its chapter, as the book numbers it"
    last = _sources(out)[-1]
    assert last.startswith("Before.") and last.endswith("</details>\n\nAfter."), "text after the toggle stays apart"
    assert "return x + 1" not in text and "NotImplementedError" in text
    assert "{solution}" in "".join(_sources(nb)), "the instructor's notebook is left as it was"


def test_fold_renders_markdown_and_maths_inside_the_toggle():
    markdown_it = pytest.importorskip("markdown_it")
    text = "\n".join(_sources(student_notebook(_notebook(), answers="fold")))
    html = markdown_it.MarkdownIt("commonmark").render(text)
    toggle = html[html.index("<details>") : html.index("</details>")]
    assert "<p>The variance halves: $\\mathrm{Var}" in toggle and "<p>A second paragraph.</p>" in toggle
    assert "<p>After.</p>" in html[html.index("</details>") :]


def test_cut_removes_every_answer_and_a_bad_switch_is_refused(tmp_path):
    text = "\n".join(_sources(student_notebook(_notebook(), answers="cut")))
    assert CHECKED_PROSE not in text and UNCHECKED_PROSE not in text and "<details>" not in text
    with pytest.raises(ValueError, match=r"answers must be one of 'fold', 'cut'"):
        student_notebook(_notebook(), answers="show")
    (tmp_path / "in").mkdir()
    (tmp_path / "in" / "09_tiny.ipynb").write_text(json.dumps(_notebook()))
    with pytest.raises(ValueError, match="answers"):
        write_student_copies(tmp_path / "in", tmp_path / "bad", answers="keep")
    assert not (tmp_path / "bad").exists(), "nothing is written on a bad switch"


def test_cli_folds_by_default_and_cuts_on_request(tmp_path, capsys):
    (tmp_path / "in").mkdir()
    (tmp_path / "in" / "09_tiny.ipynb").write_text(json.dumps(_notebook()))
    for answers, expected in (([], {"Exercise 9.2"}), (["--answers", "cut"], set())):
        out = tmp_path / f"out{len(answers)}"
        assert main(["student-copies", str(out), "--source", str(tmp_path / "in"), *answers]) == 0
        assert set(_folded("\n".join(_sources(json.loads((out / "09_tiny.ipynb").read_text()))))) == expected
    with pytest.raises(SystemExit):
        main(["student-copies", str(tmp_path / "x"), "--source", str(tmp_path / "in"), "--answers", "all"])
    capsys.readouterr()


def test_chapter_5_folds_the_noise_question_and_cuts_the_state_size_answer():
    nb = student_notebook(json.loads((ROOT / "notebooks" / "05_ctde.ipynb").read_text()), answers="fold")
    text = "\n".join(_sources(nb))
    folded = _folded(text)
    assert "misjudges distances" in folded["Exercise 5.2"] and "null result" in folded["Exercise 5.3"]
    assert "Exercise 5.1" not in folded, "state_size is checked in code: its prose answer would give it away"
    assert "8n + 1" not in text, "ch5-ex1's prose states state_size's formula"
    assert "# BEGIN SOLUTION" not in text and "{solution}" not in text
