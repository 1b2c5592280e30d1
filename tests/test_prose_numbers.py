"""Measured numbers in prose come from results files: the scanner, the allow-list, the quotes."""

import importlib.util
import json
import re
import sys
from pathlib import Path

import pytest

import mingle
from mingle.judging import quote

ROOT = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("prose_numbers", ROOT / "tools" / "prose_numbers.py")
tool = importlib.util.module_from_spec(_spec)
sys.modules["prose_numbers"] = tool  # its dataclass looks its module up there
_spec.loader.exec_module(tool)

ROLE = re.compile(r"\{result\}`([^`]+)`")


def test_no_measured_number_is_typed_into_the_prose():
    missing, unused = tool.unexplained()
    listed = "\n".join(f"{h.path}:{h.line}: {h.text}" for h in missing)
    assert not missing, f"quote these from a results file or list them in book/numbers.yml:\n{listed}"
    assert not unused, f"book/numbers.yml lists numbers no page uses any more: {unused}"


def test_the_scanner_finds_typed_numbers_and_skips_code_maths_and_quotes(tmp_path):
    page = tmp_path / "page.md"
    page.write_text(
        "---\nformat_version: 0.13\n---\n"
        "The run took 186 s and reached 0.74, with 98.5% clean episodes.\n"
        "```{code-cell} ipython3\nprint(0.123, '45 s')\n```\n"
        "Quoted: {result}`mappo_vs_ippo:episodes:d`, maths $p = 0.25$, code `lr=0.0003`,\n"
        "a plain 0.5 and 12 robots, version 3.11.7.\n"
        "**Difficulty:** ★☆☆ · about 10 min\n"
    )
    found = [(h.line, h.text) for h in tool.hits(page, tmp_path)]
    assert found == [(4, "186 s"), (4, "0.74"), (4, "98.5%")]


def test_readme_generated_blocks_are_exempt_and_nothing_else(tmp_path):
    readme = tmp_path / "README.md"
    readme.write_text("<!-- results: mappo_vs_ippo -->\n| 0.656 |\n<!-- /results -->\nit took 27 min\n")
    assert [h.text for h in tool.hits(readme, tmp_path)] == ["27 min"]


def test_an_allow_list_entry_without_its_source_is_an_error(tmp_path):
    bad = tmp_path / "numbers.yml"
    bad.write_text('- number: "0.22 m/s"\n')
    with pytest.raises(ValueError, match="source"):
        tool.allow_list(bad)


def test_every_quote_in_the_book_resolves():
    specs = [s for p in tool.pages() for s in ROLE.findall(p.read_text())]
    assert len(specs) >= 20  # chapters 6-9 and the instructors' page quote results files
    for spec in specs:
        quote(spec)  # raises ValueError naming the step a file lacks


def test_quote_reads_and_formats_the_file():
    ctde = mingle.judging.benchmark_results("mappo_vs_ippo")
    difference = ctde["comparison"]["sampled"]["difference"]
    assert quote("mappo_vs_ippo:comparison.sampled.difference:+.3f") == f"{difference:+.3f}".replace("-", "−")
    low, high = ctde["arms"]["mappo"]["summary"]["sampled"]["success_rate"]["t_interval"]
    assert quote("mappo_vs_ippo:arms.mappo.summary.sampled.success_rate.t_interval") == f"[{low:.3f}, {high:.3f}]"
    first = ctde["arms"]["ippo"]["seeds"][0]["wall_s"]
    assert quote("mappo_vs_ippo:arms.ippo.seeds.0.wall_s/60:.1f") == f"{first / 60:.1f}"
    card = json.loads((ROOT / "mingle" / "pretrained" / "doors-4.json").read_text())
    assert quote("pretrained/doors-4:frames:,d") == f"{card['frames']:,d}"


def test_a_quoted_key_may_hold_dots(tmp_path, monkeypatch):
    # an arm named "cut_0.25" beside one named "cut_0": the path finds the key with the dot
    import mingle.judging.results as results

    data = {"arms": {"cut_0": {"x": 1.0}, "cut_0.25": {"x": 2.5}, "a.b": [7, {"c.d": 3}]}}
    (tmp_path / "dots.json").write_text(json.dumps(data))
    monkeypatch.setattr(results, "results_folder", lambda: tmp_path)
    assert quote("dots:arms.cut_0.25.x:.2f") == "2.50"
    assert quote("dots:arms.cut_0.x:.2f") == "1.00"
    assert quote("dots:arms.a.b.1.c.d:d") == "3"
    with pytest.raises(ValueError, match="'cut_1'"):
        quote("dots:arms.cut_1.x")


@pytest.mark.parametrize(
    "spec, message",
    [
        ("mappo_vs_ippo:arms.maddpg.seeds", "'maddpg'"),
        ("mappo_vs_ippo:arms.mappo.seeds.99.wall_s", "'99'"),
        ("mappo_vs_ippo:arms", "not a number"),
        ("mappo_vs_ippo:command:.3f", "not a number"),
        ("mappo_vs_ippo", "<dotted.path>"),
        ("no_such_file:episodes", "no results called"),
        ("pretrained/nobody:frames", "no shipped team"),
        ("mappo_vs_ippo:episodes:.3q", "format"),
    ],
)
def test_a_bad_quote_names_what_is_wrong(spec, message):
    with pytest.raises(ValueError, match=re.escape(message)):
        quote(spec)
