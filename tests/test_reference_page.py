"""The world reference page (tools/reference_page.py) is current, and each of its tables takes
what is declared: an option's docstring entry, a metric's meaning."""

from __future__ import annotations

import importlib.util
from dataclasses import field, fields, make_dataclass
from pathlib import Path

import pytest

from mingle.world import config as world_config
from mingle.world import metrics

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("reference_page", ROOT / "tools" / "reference_page.py")
tool = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(tool)

CALM_DOC = """A world with one more option.

Attributes:
    calm: the top speed (m/s) of a calm robot,
        over two lines | with a pipe.

Notes that follow the section are no option's meaning.
"""


def _with_calm(monkeypatch, doc: str | None) -> None:
    """Declare a temporary world option ``calm`` (m/s), documented by ``doc`` (None: not at all)."""
    rule = world_config.number(0, 1, words="a speed in [0.0, 1.0] m/s")
    spec = field(default=0.0, metadata={"rule": rule, "listed": False, "stage": False})
    namespace = {} if doc is None else {"__doc__": doc}
    extended = make_dataclass(
        "WorldConfig", [("calm", float, spec)], bases=(world_config.WorldConfig,), frozen=True, namespace=namespace
    )
    monkeypatch.setattr(world_config, "WorldConfig", extended)


def test_the_reference_page_is_current():
    assert tool.OUT.read_text() == tool.render(), "run `python tools/reference_page.py`"
    assert tool.main(["--check"]) == 0


def test_check_fails_on_a_stale_page_and_a_rewrite_mends_it(tmp_path, monkeypatch):
    page = tmp_path / "book" / "reference.md"
    page.parent.mkdir()
    page.write_text(tool.render().replace("| `goal_radius` | `0.1` |", "| `goal_radius` | `0.2` |"))
    monkeypatch.setattr(tool, "ROOT", tmp_path)
    monkeypatch.setattr(tool, "OUT", page)
    assert tool.main(["--check"]) == 1
    assert tool.main([]) == 0 and page.read_text() == tool.render()
    assert tool.main(["--check"]) == 0


def test_the_page_holds_the_three_tables_and_sits_in_the_book():
    text = tool.render()
    assert world_config.options_table() in text and metrics.metrics_table() in text
    assert "```{eval-rst}\n" + tool.terms_table() + "\n```" in text
    assert "`++env.goal_radius=0.05`" in text and "`+env.reward.spacing=0.5`" in text
    toc = (ROOT / "_toc.yml").read_text()
    assert "- file: book/glossary\n      - file: book/reference\n" in toc


def test_every_option_row_has_its_docstring_meaning():
    rows = world_config.options_table().splitlines()[2:]
    names = [f.name for f in fields(world_config.WorldConfig)]
    assert len(rows) == len(names) and set(world_config.option_meanings()) == set(names)  # no entry left over
    goal = "| `goal_radius` | `0.1` | a positive finite number | a robot is on its goal when its centre is this close"
    assert any(r.startswith(goal) for r in rows)
    # several indented lines are one cell; a Sphinx role becomes code
    reward_terms = next(r for r in rows if r.startswith("| `reward_terms` |"))
    assert "name -> function of the ``StepView`` (or" in reward_terms and ":class:" not in reward_terms


def test_a_documented_temporary_option_shows_its_meaning(monkeypatch):
    _with_calm(monkeypatch, CALM_DOC)
    row = (
        "| `calm` | `0.0` | a speed in [0.0, 1.0] m/s | the top speed (m/s) of a calm robot, over two lines"
        " \\| with a pipe. |"
    )
    assert row in world_config.options_table().splitlines()
    assert row in tool.render()
    # the base's entries still count: calm's class documents calm only
    assert "| `goal_radius` | `0.1` |" in world_config.options_table()


def test_an_undocumented_option_is_refused_by_name(monkeypatch):
    _with_calm(monkeypatch, None)
    with pytest.raises(ValueError, match=r"\['calm'\] have no entry in WorldConfig's docstring"):
        world_config.options_table()
    _with_calm(monkeypatch, "Attributes:\n    calmer: a different option.")
    with pytest.raises(ValueError, match="calm"):
        tool.render()


def test_every_shipped_metric_has_a_meaning_and_its_summary():
    rows = metrics.metrics_table().splitlines()[2:]
    assert [r.split(" | ")[0] for r in rows] == [f"| `{name}`" for name in metrics.STEP_METRICS]
    assert all(m.meaning for m in metrics.STEP_METRICS.values())
    assert "| `min_gap_m` | `min_gap_m`: its smallest value in the episode (nan if never finite) | the gap (m" in (
        metrics.metrics_table()
    )


def test_a_temporary_metric_shows_its_meaning(monkeypatch):
    near = metrics.StepMetric(lambda v, r: v.dist < 0.5, summary="mean", meaning="1 while within 0.5 m | of the goal")
    monkeypatch.setitem(metrics.STEP_METRICS, "near_goal", near)
    row = (
        "| `near_goal` | `near_goal`: its mean over the episode's steps and robots"
        " | 1 while within 0.5 m \\| of the goal |"
    )
    assert metrics.metrics_table().splitlines()[-1] == row
    assert row in tool.render()
