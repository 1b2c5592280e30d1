"""The notebooks readers open (``notebooks/*.ipynb`` from the Colab buttons, and the student
copies) show the book's text as plain Markdown: no MyST left, the numbers of the results files,
exercises, solutions, references and citations as the book shows them; and the committed
notebooks are what their ``.md`` sources give today."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
import yaml

from mingle.judging import quote
from mingle.readers import (
    GLUE_STAND_IN,
    Context,
    Index,
    Reference,
    convert_markdown,
    glued_values,
    leftover_myst,
    reader_from_source,
)
from mingle.students import write_student_copies

ROOT = Path(__file__).resolve().parents[1]
SOURCES = sorted((ROOT / "notebooks").glob("*.md"))
# what a reader must never see: a role, a directive fence (backtick or colon), a target
ROLE = re.compile(r"\{[A-Za-z][\w:.+-]*\}`")
FENCE = re.compile(r"^\s*(?:```+|:::+)\s*\{", re.MULTILINE)
TARGET = re.compile(r"^\([\w.:-]+\)=\s*$", re.MULTILINE)


def _markdown(path: Path) -> list[str]:
    nb = json.loads(path.read_text())
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "markdown"]


@pytest.fixture(scope="module")
def students(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("students")
    write_student_copies(ROOT / "notebooks", out)
    return out


def _opened(students: Path) -> list[Path]:
    """The reader notebooks, the student copies and the students' edition's notebooks (student/notebooks)."""
    committed = sorted((ROOT / "student" / "notebooks").glob("*.ipynb"))
    return sorted((ROOT / "notebooks").glob("*.ipynb")) + sorted(students.glob("*.ipynb")) + committed


def test_every_chapter_has_a_reader_notebook_and_a_student_copy(students):
    names = [p.with_suffix(".ipynb").name for p in SOURCES]
    assert names and names == [p.name for p in sorted((ROOT / "notebooks").glob("*.ipynb"))]
    assert names == [p.name for p in sorted(students.glob("*.ipynb"))]


def test_no_notebook_a_reader_opens_shows_myst(students):
    left = {}
    for path in _opened(students):
        for text in _markdown(path):
            found = ROLE.findall(text) + FENCE.findall(text) + TARGET.findall(text)
            if found:
                left.setdefault(path.relative_to(path.parents[1]).as_posix(), []).extend(found)
    assert not left, f"raw MyST in notebooks readers open: {left}"


@pytest.mark.parametrize("source", SOURCES, ids=lambda p: p.stem)
def test_the_committed_reader_notebook_is_current(source):
    fresh = reader_from_source(source)
    committed = json.loads(source.with_suffix(".ipynb").read_text())
    want = [(c.cell_type, c.source, dict(c.metadata)) for c in fresh.cells]
    got = [(c["cell_type"], "".join(c["source"]), c["metadata"]) for c in committed["cells"]]
    hint = f"{source.name} changed (or a results file it quotes did): run `make notebooks`"
    assert len(got) == len(want), hint
    for i, (w, g) in enumerate(zip(want, got, strict=True)):
        assert w == g, f"{hint}; cell {i} differs"
    assert committed["metadata"] == dict(fresh.metadata), hint


def test_a_quoted_number_is_the_results_files(students):
    spec = re.search(r"\{result\}`([^`]+)`", (ROOT / "notebooks" / "06_reward_shaping.md").read_text())[1]
    value = quote(spec)
    for folder in (ROOT / "notebooks", students):
        text = "\n".join(_markdown(folder / "06_reward_shaping.ipynb"))
        assert value in text, f"{spec} ({value}) is not in {folder.name}/06_reward_shaping.ipynb"


def test_exercises_solutions_citations_and_references_read_as_the_book_shows_them(students):
    chapter = "\n".join(_markdown(ROOT / "notebooks" / "05_ctde.ipynb"))
    first = "**Exercise 5.1** (Difficulty: ★★☆ · about 20 min (part b adds two short training runs))"
    assert first + "\n\n> (a) Write `state_size(" in chapter
    assert "**Solution to Exercise 5.2**" in chapter and "MAPPO** (Yu et al., 2022)" in chapter
    assert "Exercise 4.1 together reproduce" in "\n".join(_markdown(ROOT / "notebooks" / "04_mappo_from_parts.ipynb"))
    assert GLUE_STAND_IN in "\n".join(_markdown(ROOT / "notebooks" / "04_mappo_from_parts.ipynb"))
    assert "> **In this chapter**\n>\n> **You will**" in chapter
    copy = "\n".join(_markdown(students / "05_ctde.ipynb"))
    assert "**Exercise 5.1**" in copy and "Solution to" not in copy, "a student copy has no solution"


def _context(base_url: str | None = None) -> Context:
    pages = {
        "notebooks/05_demo": "# 5. Demo\n\n:::{exercise}\n:label: ch5-ex1\nFirst.\n:::\n\n"
        ":::{exercise}\n:label: ch5-ex2\nSecond.\n:::\n\n(the-section)=\n## The *section*\n",
        "book/glossary": "# Glossary\n",
    }
    bibliography = {"yu2022mappo": Reference("Yu et al.", "2022"), "ng1999shaping": Reference("Ng et al.", "1999")}
    return Context("notebooks/05_demo", Index.of_pages(pages), bibliography, base_url)


SNIPPET = """(the-section)=
## The section
% an author's comment

A number {result}`SPEC`, a glued {glue:text}`ch4_wall_s:.0f`, see {numref}`ch5-ex2`,
{numref}`Exercise %s <ch5-ex1>`, {ref}`the-section`, {ref}`this part <the-section>`,
{doc}`05_demo`, {doc}`../book/glossary`, {cite}`yu2022mappo,ng1999shaping` and
{cite:t}`ng1999shaping`, a {term}`policy` and a {term}`critic <Critic>`; in code `` {numref}`x` ``.

:::{exercise}
:label: ch5-ex1
**Difficulty:** ★☆☆ · about 5 min

Do it ({cite}`yu2022mappo`).
:::

:::{solution} ch5-ex1
:class: dropdown
Done, as {numref}`ch5-ex1` asked.
:::

```{exercise}
:label: ch5-ex2
Second.
```

:::{admonition} Key point
:class: tip
Remember **this**.

* and this
:::

:::{note}
A note.
:::

:::{admonition} Answer
:class: dropdown
Folded, with $x$.
:::

```python
x = "{cite}`not-a-role`"
```
"""


def test_the_converter_turns_each_construct_into_plain_markdown():
    spec = "shaping_corridor:arms.shaped.summary.seeds"
    out = convert_markdown(SNIPPET.replace("SPEC", spec), _context())
    body, code = out.split("```python")
    kept = "`` {numref}`x` ``"  # a code span: MyST shown as code, on purpose
    assert not leftover_myst(body.replace(kept, "")), leftover_myst(body)
    assert out.startswith("## The section\n\nA number"), "targets and comments are dropped"
    assert f"A number {quote(spec)}, a glued {GLUE_STAND_IN}, see Exercise 5.2,\nExercise 5.1, The section," in out
    assert "this part,\nChapter 5, Glossary, (Yu et al., 2022; Ng et al., 1999) and\nNg et al. (1999)" in out
    assert f"a policy and a critic; in code {kept}." in out, "code spans are left alone"
    exercise = (
        "<!-- exercise ch5-ex1 -->\n**Exercise 5.1** (Difficulty: ★☆☆ · about 5 min)\n\n> Do it ((Yu et al., 2022))."
    )
    assert exercise in out
    assert "<!-- solution ch5-ex1 -->\n**Solution to Exercise 5.1**\n\nDone, as Exercise 5.1 asked.\n\n" in out
    assert "<!-- end solution -->" in out and ":class:" not in out
    assert "**Exercise 5.2**\n\n> Second." in out, "backtick fences too, numbered in page order"
    assert "> **Key point**\n>\n> Remember **this**.\n>\n> * and this" in out
    assert "> **Note**\n>\n> A note." in out
    assert "<details>\n<summary>Answer</summary>\n\nFolded, with $x$.\n\n</details>" in out, "a dropdown stays closed"
    assert code == '\nx = "{cite}`not-a-role`"\n```\n', "code blocks are left alone"


def test_references_become_links_where_the_book_is_hosted():
    out = convert_markdown("{numref}`ch5-ex1` and {doc}`../book/glossary`", _context("https://example.org/book/"))
    assert out == (
        "[Exercise 5.1](https://example.org/book/notebooks/05_demo.html#ch5-ex1) and "
        "[Glossary](https://example.org/book/book/glossary.html)"
    )


def test_an_unknown_label_or_citation_is_an_error():
    with pytest.raises(ValueError, match="no label"):
        convert_markdown("{numref}`ch9-ex9`", _context())
    with pytest.raises(ValueError, match="not in the bibliography"):
        convert_markdown("{cite}`nobody2000`", _context())


def test_the_book_builds_from_the_sources_and_its_colab_buttons_open_the_reader_notebooks():
    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    assert "notebooks/*.ipynb" in config["exclude_patterns"] and "notebooks/*.md" not in config["exclude_patterns"]
    built = [ROOT / "_build" / d / "_build" / "html" / "notebooks" / "05_ctde.html" for d in ("check", "browser")]
    built += [ROOT / "_build" / "html" / "notebooks" / "05_ctde.html"]
    pages = [p for p in built if p.is_file()]
    if not pages:
        pytest.skip("no built book here (make book-check builds one)")
    repo, branch = config["repository"]["url"].removeprefix("https://github.com/"), config["repository"]["branch"]
    want = f"https://colab.research.google.com/github/{repo}/blob/{branch}/notebooks/05_ctde.ipynb"
    for page in pages:
        assert want in page.read_text(), f"{page}: the Colab button does not open {want}"


def test_an_executed_copy_quotes_the_numbers_its_cells_glued():
    """The book's download is the executed notebook: its glued values are known, as myst-nb stores them."""
    prefix = "application/papermill.record/"
    output = {
        "output_type": "display_data",
        "data": {f"{prefix}text/plain": "186.42"},
        "metadata": {"scrapbook": {"name": "ch4_wall_s", "mime_prefix": prefix}},
    }
    nb = {"cells": [{"cell_type": "code", "source": "glue(...)", "metadata": {}, "outputs": [output]}]}
    ctx = _context()
    ctx.glue = glued_values(nb)
    assert convert_markdown("took {glue:text}`ch4_wall_s:.0f` s", ctx) == "took 186 s"
    assert convert_markdown("took {glue:text}`ch4_wall_s:.0f` s", _context()) == f"took {GLUE_STAND_IN} s"
