"""The chapters: reader notebooks that run their sources' code, Colab set-up, student copies."""

import json
import re
from pathlib import Path

import jupytext
import pytest
import torch
import yaml

from mingle.students import SOLUTION_PROMPTS, SOLUTION_TAG, strip_code, student_notebook

ROOT = Path(__file__).resolve().parents[1]
CONFIG = yaml.safe_load((ROOT / "_config.yml").read_text())


def chapters() -> list[str]:
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    files = [c["file"] for part in toc["parts"] for c in part["chapters"]]
    return [f for f in files if f.startswith("notebooks/")]


@pytest.mark.parametrize("chapter", chapters())
def test_the_reader_notebook_runs_the_sources_code_unchanged(chapter):
    """The .ipynb is generated from the .md (tests/test_reader_notebooks.py checks it is current):
    the same cells, code cells with the same source, tags and metadata, and no outputs."""
    md, ipynb = ROOT / f"{chapter}.md", ROOT / f"{chapter}.ipynb"
    assert md.is_file() and ipynb.is_file(), f"{chapter}: both .md and .ipynb must be committed"
    text, nb = jupytext.read(md), jupytext.read(ipynb)
    assert [c.cell_type for c in text.cells] == [c.cell_type for c in nb.cells], f"{chapter}: run `make notebooks`"
    code = [(c.source, c.metadata) for c in text.cells if c.cell_type == "code"]
    assert code == [(c.source, c.metadata) for c in nb.cells if c.cell_type == "code"], (
        f"{chapter}: code cells differ from the source; run `make notebooks`"
    )
    raw = json.loads(ipynb.read_text())
    assert all(not c.get("outputs") for c in raw["cells"] if c["cell_type"] == "code"), f"{chapter}: has outputs"
    assert "jupytext" not in raw["metadata"], f"{chapter}: a reader notebook is not paired (the .md is the source)"


@pytest.mark.parametrize("chapter", chapters())
def test_colab_cell_installs_the_pinned_kit_only_in_colab(chapter):
    nb = jupytext.read(ROOT / f"{chapter}.md")
    first = next(c.source for c in nb.cells if c.cell_type == "code")
    assert 'if "google.colab" in sys.modules:' in first
    archive = f"{CONFIG['repository']['url']}/archive/refs/heads/main.zip"  # the tree without the run folders
    assert archive in first, "the repository URL must match _config.yml"
    for pin in ("torchrl==0.14.1", "tensordict==0.14.3", "vmas==1.5.2"):
        assert pin in first
    assert not re.search(r"\btorch==", first), "Colab's own torch must be kept"


@pytest.mark.parametrize("chapter", chapters())
def test_every_chapter_has_goals_time_and_exercises(chapter):
    text = (ROOT / f"{chapter}.md").read_text()
    assert "In this chapter" in text and "**Time:**" in text
    assert "## Exercises" in text and "{exercise}" in text


@pytest.mark.parametrize("chapter", chapters())
def test_every_code_exercise_is_followed_by_a_check(chapter):
    cells = [c for c in jupytext.read(ROOT / f"{chapter}.md").cells if c.cell_type == "code"]
    for i, cell in enumerate(cells):
        if "# BEGIN SOLUTION" in cell.source:
            following = cells[i + 1].source if i + 1 < len(cells) else ""
            assert "mingle.exercises.check(" in following, f"{chapter}: exercise cell {i} has no check cell after it"


@pytest.mark.parametrize("chapter", chapters())
def test_code_solutions_are_folded_in_the_book(chapter):
    """A solution cell renders closed, behind "Show solution", right under its exercise."""
    for cell in jupytext.read(ROOT / f"{chapter}.md").cells:
        if cell.cell_type == "code" and "# BEGIN SOLUTION" in cell.source:
            head = cell.source.splitlines()[0]
            assert SOLUTION_TAG in cell.metadata.get("tags", []), (
                f"{chapter}: tag the solution cell {head!r} hide-input"
            )
            assert cell.metadata.get("mystnb", {}) == SOLUTION_PROMPTS, (
                f"{chapter}: {head!r} needs the solution prompts"
            )


@pytest.mark.parametrize("chapter", chapters())
def test_no_reader_sees_test_markers_or_hand_numbered_exercises(chapter):
    text = (ROOT / f"{chapter}.md").read_text()
    assert "NBVAL_" not in text, f"{chapter}: nbval markers compare nothing (the notebooks have no outputs)"
    bare = re.findall(r"\b[Ee]xercises? \d+(?:\.\d+)?\b", text)
    assert not bare, f"{chapter}: refer to an exercise by its label ({{numref}}`chN-exM`), not by number: {bare}"


def test_solution_lines_become_not_implemented_at_their_indentation():
    source = "def f(x):\n    # BEGIN SOLUTION\n    y = x + 1\n    return y\n    # END SOLUTION\n\nprint(f)"
    stripped = strip_code(source)
    assert stripped.splitlines()[1].startswith('    raise NotImplementedError("exercise')
    assert "x + 1" not in stripped and stripped.endswith("print(f)")
    with pytest.raises(ValueError, match="without '# END SOLUTION'"):
        strip_code("# BEGIN SOLUTION\nx = 1")
    with pytest.raises(ValueError, match="without '# BEGIN SOLUTION'"):
        strip_code("x = 1\n# END SOLUTION")


def test_student_notebook_drops_solutions_and_keeps_the_rest():
    nb = {
        "cells": [
            {"cell_type": "markdown", "source": ":::{exercise}\n:label: a\nDo it.\n:::", "metadata": {}},
            {"cell_type": "markdown", "source": ":::{solution} a\n:class: dropdown\nDone.\n:::", "metadata": {}},
            {
                "cell_type": "markdown",
                "source": "Intro.\n\n:::{exercise}\n:label: b\nAsk.\n:::\n\n:::{solution} b\nAnswer.\n:::\n\nAfter.",
                "metadata": {},
            },
            {
                "cell_type": "code",
                "source": ["def g():\n", "    # BEGIN SOLUTION\n", "    return 1\n", "    # END SOLUTION\n"],
                "metadata": {},
                "outputs": [],
                "execution_count": None,
            },
        ],
        "metadata": {},
        "nbformat": 4,
        "nbformat_minor": 5,
    }
    out = student_notebook(nb, answers="cut")
    assert [c["cell_type"] for c in out["cells"]] == ["markdown", "markdown", "code"]
    mixed = out["cells"][1]["source"]
    assert "Answer." not in mixed and "Ask." in mixed and mixed.endswith("After.")
    assert "return 1" not in out["cells"][2]["source"] and "NotImplementedError" in out["cells"][2]["source"]


def test_student_copy_unfolds_the_cell_it_asks_to_fill_in():
    folded = {"tags": ["hide-input", "keep-me"], "mystnb": {**SOLUTION_PROMPTS, "number_source_lines": True}}
    cells = [
        {
            "cell_type": "code",
            "source": "def g():\n    # BEGIN SOLUTION\n    return 1\n    # END SOLUTION",
            "metadata": folded,
        },
        {"cell_type": "code", "source": "g = check('g', g)", "metadata": {"tags": ["hide-input"]}, "outputs": []},
        {
            "cell_type": "code",
            "source": "def h():\n    # BEGIN SOLUTION\n    return 2\n    # END SOLUTION",
            "metadata": {},
        },
    ]
    nb = {"cells": [{**c, "outputs": [], "execution_count": None} for c in cells], "metadata": {}}
    out = student_notebook(nb)["cells"]
    assert out[0]["metadata"] == {"tags": ["keep-me"], "mystnb": {"number_source_lines": True}}
    assert out[1]["metadata"] == {"tags": ["hide-input"]}, "only solution cells are unfolded"
    assert out[2]["metadata"] == {}
    assert folded["tags"] == ["hide-input", "keep-me"], "the instructor's notebook is left as it was"
    copies = [student_notebook(json.loads((ROOT / f"{c}.ipynb").read_text())) for c in chapters()]
    for cell in (c for nb in copies for c in nb["cells"] if "NotImplementedError" in "".join(c["source"])):
        assert SOLUTION_TAG not in cell["metadata"].get("tags", []) and "mystnb" not in cell["metadata"]


def test_strict_checks_raise_on_anything_but_a_pass(monkeypatch, capsys):
    import mingle.exercises as ex

    def unfinished(payoff, opponent):
        raise NotImplementedError

    assert ex.check("best_response", unfinished) is ex.solution("best_response")  # a student: fall back
    assert "not implemented yet" in capsys.readouterr().out
    monkeypatch.setenv("MINGLE_STRICT_CHECKS", "1")
    with pytest.raises(AssertionError, match="not implemented"):
        ex.check("best_response", unfinished)
    assert ex.check("best_response", ex.solution("best_response")) is ex.solution("best_response")


def test_a_wrong_answer_gets_a_helpful_message():
    import mingle.exercises as ex

    result = ex.assess("best_response", lambda payoff, opponent: int((payoff @ opponent).argmin()))
    assert result.status == "failed"
    for part in ("input:", "expected:", "got:", "hint:"):
        assert part in result.message
    assert ex.assess("best_response", ex.solution("best_response")).passed

    def unfinished(payoff, opponent):
        raise NotImplementedError

    assert ex.assess("best_response", unfinished).status == "not implemented"
    crashed = ex.assess("best_response", lambda payoff, opponent: payoff @ opponent)  # a tensor, not an index
    assert crashed.status == "failed" and "got:" in crashed.message
    with pytest.raises(ValueError, match="unknown exercise"):
        ex.assess("no-such-exercise", unfinished)


def test_chapters_train_on_the_cpu_unless_a_device_is_asked_for(monkeypatch):
    from mingle.notebook import DEVICE_ENV, device, versions

    monkeypatch.delenv(DEVICE_ENV, raising=False)
    assert device() == torch.device("cpu")
    monkeypatch.setenv(DEVICE_ENV, "gpu0")
    with pytest.raises(ValueError, match="MINGLE_DEVICE must name a torch device"):
        device()
    if not torch.cuda.is_available():
        monkeypatch.setenv(DEVICE_ENV, "cuda")
        with pytest.raises(ValueError, match="finds no CUDA GPU"):
            device()
        monkeypatch.delenv(DEVICE_ENV)
        assert versions().endswith("no GPU found; chapters train on the CPU (the book's timings are for 2 CPU cores)")
    assert f"torch {torch.__version__}," in versions()


@pytest.mark.parametrize("chapter", chapters())
def test_the_first_cell_prints_the_versions_and_the_gpu(chapter):
    nb = jupytext.read(ROOT / f"{chapter}.md")
    first = next(c.source for c in nb.cells if c.cell_type == "code")
    assert first.rstrip().splitlines()[-1].startswith("print(versions())")
