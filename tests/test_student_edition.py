"""The students' edition: the committed student notebooks are current and hold no solution, the
edition's pages are the chapters without solutions, and its Colab buttons open those notebooks."""

from __future__ import annotations

import importlib.util
import json
import re
import sys
from pathlib import Path

import pytest

from mingle.readers import leftover_myst
from mingle.students import (
    BEGIN,
    STUDENT_DIR,
    checked_exercises,
    checked_in_myst,
    student_book_notebook,
    student_myst,
    write_student_copies,
)

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted((ROOT / "notebooks").glob("[0-9][0-9]_*.md"))
STUDENTS = ROOT / STUDENT_DIR / "notebooks"


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


readers_tool = _load("reader_notebooks", ROOT / "tools" / "reader_notebooks.py")
book_tool = _load("student_book", ROOT / "tools" / "student_book.py")
browser = _load("browser_test", ROOT / "tools" / "browser_test.py")


def _cells(path: Path) -> list[dict]:
    return json.loads(path.read_text())["cells"]


def _source(cell: dict) -> str:
    return "".join(cell["source"]) if isinstance(cell["source"], list) else cell["source"]


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: p.stem)
def test_the_committed_student_notebook_is_what_make_notebooks_writes(source):
    (_, _), (target, text) = readers_tool.targets(source)
    assert target == STUDENTS / f"{source.stem}.ipynb"
    assert target.is_file(), f"{target.relative_to(ROOT)} is missing: run `make notebooks`"
    assert target.read_text() == text, f"{target.relative_to(ROOT)} is not current: run `make notebooks`"


def test_every_chapter_has_a_student_notebook_and_nothing_else_is_there():
    assert [p.stem for p in SOURCES] == [p.stem for p in sorted(STUDENTS.glob("*.ipynb"))]
    assert sorted(p.name for p in STUDENTS.iterdir()) == sorted(f"{p.stem}.ipynb" for p in SOURCES)


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: p.stem)
def test_a_student_notebook_keeps_every_exercise_and_holds_no_solution_nor_myst(source):
    reader, student = _cells(source.with_suffix(".ipynb")), _cells(STUDENTS / f"{source.stem}.ipynb")
    text = "\n".join(_source(c) for c in student)
    assert BEGIN not in text and "<!-- solution " not in text and "**Solution to " not in text
    markdown = [_source(c) for c in student if c["cell_type"] == "markdown"]
    assert not [m for m in markdown if leftover_myst(m)], "raw MyST in a student notebook"
    exercises = "\n".join(_source(c) for c in reader).count("<!-- exercise ")
    assert text.count("<!-- exercise ") == exercises, "every exercise stays in the student notebook"
    solutions = sum(BEGIN in _source(c) for c in reader if c["cell_type"] == "code")
    assert text.count("raise NotImplementedError") >= solutions, "each code solution leaves a line to fill in"


def test_the_student_notebooks_are_the_student_copies(tmp_path):
    """What Colab opens from the students' edition is what `python -m mingle student-copies` hands out."""
    write_student_copies(ROOT / "notebooks", tmp_path)
    for path in sorted(tmp_path.glob("*.ipynb")):
        copy, committed = _cells(path), _cells(STUDENTS / path.name)
        assert [(c["cell_type"], _source(c)) for c in copy] == [(c["cell_type"], _source(c)) for c in committed]


SNIPPET = """Intro.

:::{exercise}
:label: ex-code
Write it.
:::

:::{solution} ex-code
:class: dropdown
The code, in words.
:::

::::{admonition} Quiz
:class: tip
:::{solution} ex-idea
:class: dropdown
Because $x > 0$.

```python
:::{solution} not-a-directive
```
:::
::::

```{code-cell} ipython3
:::{solution} in-code
```
"""


def test_a_solution_answered_in_code_is_cut_and_a_conceptual_one_folded():
    titles = {"ex-code": "Exercise 5.1", "ex-idea": "Exercise 5.2"}
    out = student_myst(SNIPPET, {"ex-code"}, titles)
    assert "The code, in words" not in out and "{solution} ex-code" not in out
    folded = ":::{admonition} Self-check answer (Exercise 5.2)\n:class: dropdown\nBecause $x > 0$."
    assert folded in out, "inside another directive too, with its body as it was"
    assert "```python\n:::{solution} not-a-directive\n```" in out, "code blocks are left alone"
    assert "```{code-cell} ipython3\n:::{solution} in-code\n```" in out
    assert out.startswith("Intro.\n\n:::{exercise}\n:label: ex-code\nWrite it.\n:::"), "the exercise stays"
    cut = student_myst(SNIPPET, set(), titles, answers="cut")
    assert "Self-check" not in cut and "Because" not in cut and "The code, in words" not in cut
    with pytest.raises(ValueError, match="answers must be one of"):
        student_myst(SNIPPET, set(), titles, answers="hide")


def _executed() -> dict:
    out = {"output_type": "stream", "name": "stdout", "text": "ok\n"}
    cells = [
        {"cell_type": "markdown", "metadata": {}, "source": ":::{exercise}\n:label: ex-code\nWrite it.\n:::"},
        {
            "cell_type": "code",
            "metadata": {"tags": ["hide-input"], "mystnb": {"code_prompt_show": "Show solution"}},
            "source": f"def f(x):\n    {BEGIN}\n    return x\n    # END SOLUTION\n",
            "outputs": [out],
            "execution_count": 3,
        },
        {"cell_type": "markdown", "metadata": {}, "source": ":::{solution} ex-code\n:class: dropdown\nx.\n:::"},
        {"cell_type": "code", "metadata": {}, "source": 'f = check("f", f)', "outputs": [out], "execution_count": 4},
        {"cell_type": "code", "metadata": {}, "source": "plot(f)", "outputs": [out], "execution_count": 5},
    ]
    return {"cells": cells, "metadata": {"jupytext": {}, "source_map": [1], "kernelspec": {"name": "python3"}}}


@pytest.mark.parametrize("source", SOURCES[1:6], ids=lambda p: p.stem)
def test_the_exercises_answered_in_code_are_the_student_copies(source):
    """The edition and the student copies cut the same solutions (read from MyST or from Markdown)."""
    myst = json.loads(json.dumps(book_tool.executed_chapter(None, f"notebooks/{source.stem}")))
    assert checked_in_myst(myst) == checked_exercises(json.loads(source.with_suffix(".ipynb").read_text()))
    assert checked_in_myst(myst), f"{source.stem} has exercises answered in code"


def test_a_chapter_of_the_students_edition_keeps_the_outputs_but_not_the_solution():
    nb = student_book_notebook(_executed(), {"ex-code"}, {"ex-code": "Exercise 1.1"})
    kinds = [c["cell_type"] for c in nb["cells"]]
    assert kinds == ["markdown", "code", "code", "code"], "the cell left empty by the cut solution is dropped"
    solution, check, plot = nb["cells"][1:]
    assert "return x" not in solution["source"] and "raise NotImplementedError" in solution["source"]
    assert solution["metadata"] == {} and solution["outputs"] == [] and solution["execution_count"] is None
    assert check["outputs"] == [], "the check's output showed the reference solution passing"
    assert plot["outputs"] == _executed()["cells"][4]["outputs"], "every other output stays"
    assert nb["metadata"] == {"kernelspec": {"name": "python3"}}


def test_the_students_edition_opens_the_student_notebooks():
    config = book_tool.student_config(executed=True)
    assert config["repository"]["path_to_book"] == STUDENT_DIR and config["execute"]["execute_notebooks"] == "off"
    assert "mystnb.glue" not in config["sphinx"]["config"]["suppress_warnings"], "executed: glued numbers must resolve"
    assert "mystnb.glue" in book_tool.student_config(executed=False)["sphinx"]["config"]["suppress_warnings"]
    assert "notebooks/*.ipynb" not in config["exclude_patterns"], "the chapters' sources are notebooks there"
    for docname in book_tool.chapters():
        url = browser.colab_url(config, f"{docname}.html")
        assert url.endswith(f"/blob/main/{STUDENT_DIR}/{docname}.ipynb")
        assert browser.notebook_problem(ROOT / browser.launched_notebook(config, f"{docname}.html"), "students") is None
    assert browser.notebook_problem(ROOT / "notebooks" / "05_ctde.ipynb", "students"), "the instructors' has solutions"
    assert browser.notebook_problem(ROOT / "notebooks" / "05_ctde.ipynb", "instructors") is None
    assert "not in the checkout" in browser.notebook_problem(ROOT / "nowhere.ipynb", "instructors")


def test_the_edition_is_written_from_the_sources_and_refuses_a_cache_without_their_run(tmp_path):
    src = tmp_path / "src"
    written = book_tool.write_source(None, src)  # an instructors' build with execution off: no outputs
    assert sorted(p.name for p in written) == [f"{p.stem}.ipynb" for p in SOURCES]
    assert (src / "book").resolve() == ROOT / "book" and (src / "_toc.yml").is_file()
    for path in written:
        text = "\n".join(_source(c) for c in _cells(path))
        assert not re.search(r"[:`]{3,}\{solution\}", text) and BEGIN not in text, f"{path.name} has a solution"
        exercises = re.compile(r"^[:`]{3,}\{exercise\}", re.MULTILINE)
        source = (ROOT / "notebooks" / f"{path.stem}.md").read_text()
        assert len(exercises.findall(text)) == len(exercises.findall(source)), f"{path.name} lost an exercise"
    assert book_tool.write_source(None, src) == [], "nothing changed: nothing is rewritten"
    with pytest.raises(FileNotFoundError, match="make book"):
        book_tool.write_source(tmp_path / "no-cache", src)
    from jupyter_cache import get_cache

    get_cache(tmp_path / "cache").list_cache_records()  # an empty cache: no chapter's run in it
    with pytest.raises(ValueError, match="has no run of notebooks/00_welcome.md"):
        book_tool.write_source(tmp_path / "cache", src)


def _built() -> list[Path]:
    sites = [ROOT / "_build" / d / "_build" / "html" for d in ("student", "browser-student")]
    return [s for s in sites if (s / "notebooks" / "05_ctde.html").is_file()]


@pytest.mark.skipif(not _built(), reason="no students' edition built here (make book-student)")
def test_a_built_students_edition_has_no_solution_and_opens_the_student_notebooks():
    for site in _built():
        for page in sorted((site / "notebooks").glob("*.html")):
            html = page.read_text()
            assert 'class="solution' not in html and "Show solution" not in html, f"{page}: a solution"
            links = set(re.findall(r'https://colab\.research\.google\.com/[^"]+', html))
            assert len(links) == 1 and links.pop().endswith(f"/blob/main/{STUDENT_DIR}/notebooks/{page.stem}.ipynb")
