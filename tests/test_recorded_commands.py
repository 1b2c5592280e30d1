"""Every results file's recorded command still runs: its script exists and its command line
parses (each script is run up to its argument parser, which is stopped there, so nothing trains).
The one kind of exception must say so in its file: a results file whose recipe was renamed after
it was written keeps the command that wrote it, with a ``renamed`` note saying so."""

import argparse
import json
import runpy
import shlex
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RESULTS = sorted((ROOT / "mingle" / "results").glob("*.json"))


class Parsed(Exception):
    """Raised by the patched parser once the command line has parsed."""


def _commands() -> list[tuple[str, str, dict | None]]:
    out = []
    for path in RESULTS:
        data = json.loads(path.read_text())
        if data.get("command"):
            out.append((path.stem, data["command"], data.get("renamed")))
    return out


def parses(command: str, monkeypatch) -> bool:
    """Run ``command``'s script as ``__main__`` up to its argument parser: whether it parsed."""
    words = shlex.split(command)
    assert words[0] == "python", command
    script, argv = ROOT / words[1], words[2:]
    assert script.is_file(), f"{command}: no {words[1]}"
    if not argv:  # nothing to parse: a script that takes no arguments
        return True
    original = argparse.ArgumentParser.parse_args

    def stop(self, args=None, namespace=None):
        original(self, args, namespace)  # exits 2 on a bad command line
        raise Parsed

    monkeypatch.setattr(argparse.ArgumentParser, "parse_args", stop)
    monkeypatch.setattr(sys, "argv", [str(script), *argv])
    monkeypatch.syspath_prepend(str(script.parent))
    try:
        runpy.run_path(str(script), run_name="__main__")
    except Parsed:
        return True
    except SystemExit as exit:
        return exit.code == 0
    return False


@pytest.mark.parametrize(("name", "command", "renamed"), _commands(), ids=[n for n, *_ in _commands()])
def test_the_recorded_command_parses(name, command, renamed, monkeypatch):
    if renamed is not None:  # the command of another name: it must not parse, and the note must say why
        assert not parses(command, monkeypatch) and "the command is the one that wrote this file" in renamed["note"]
        return
    assert parses(command, monkeypatch), f"{name}: the recorded command no longer parses: {command}"


def test_a_command_the_script_no_longer_takes_is_caught(monkeypatch):
    assert not parses("python benchmarks/update_cost.py --rounds 3 --no-such-option", monkeypatch)


def test_a_bare_results_name_with_dots_goes_to_the_results_folder(monkeypatch, tmp_path):
    # an arm such as ``mb_1500_filter_cut_0.25`` names a results file with a dot in it
    from mingle.judging import results

    monkeypatch.setattr(results, "results_folder", lambda: tmp_path / "results")
    monkeypatch.chdir(tmp_path)
    out = results.write_results("mode_failures_cut_0.25-3M", {"x": float("nan")})
    assert out == tmp_path / "results" / "mode_failures_cut_0.25-3M.json"
    assert out.read_text() == '{\n "x": null\n}\n'
    assert results.write_results("here.json", {}) == Path("here.json") and (tmp_path / "here.json").is_file()
