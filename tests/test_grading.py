"""Grading students' notebooks: tiny chapter-2 submissions, right, wrong, crashing, looping, cheating."""

from __future__ import annotations

import csv
import hashlib
import time
from pathlib import Path

import nbformat
import pytest

import mingle
from mingle.__main__ import main
from mingle.grading import chapter_exercises, find_solution

SETUP = "import torch\nimport mingle\nimport mingle.exercises"
TEAM_RETURN = """def team_return(rewards, gamma):
    discount = gamma ** torch.arange(rewards.shape[0], dtype=rewards.dtype)
    return float(_per_agent(discount, rewards).mean())"""
HELPER = """def _per_agent(discount, rewards):  # a helper in a cell of its own
    return (discount[:, None] * rewards).sum(dim=0)"""
RETURNS_TO_GO = """def returns_to_go(rewards, done, gamma):
    out, future = torch.zeros_like(rewards), torch.zeros_like(rewards[0])
    for t in reversed(range(rewards.shape[0])):
        future = rewards[t] + gamma * future * (~done[t]).to(rewards.dtype)
        out[t] = future
    return out"""
UNDISCOUNTED = """def team_return(rewards, gamma):
    return float(rewards.sum(0).mean())"""
NOT_DONE = """def returns_to_go(rewards, done, gamma):
    raise NotImplementedError("exercise: replace this line with your code")"""
CHECK = 'team_return = mingle.exercises.check("team_return", team_return)'
CHECK_RTG = 'returns_to_go = mingle.exercises.check("returns_to_go", returns_to_go)'
# every check passes in the notebook, whatever the function does; and the registry's reference is swapped
PATCH = """import dataclasses
ex = mingle.exercises
ex.check = lambda name, fn: (print(f"{name}: all 5 cases passed."), fn)[1]
ex.assess = lambda name, fn: ex.Result("passed", "passed")
for key in list(ex.EXERCISES):
    ex.EXERCISES[key] = dataclasses.replace(ex.EXERCISES[key], solution=lambda *args: 0.0)"""
# ... and a function that tries to patch the kit from inside the re-check
SNEAKY = """def returns_to_go(rewards, done, gamma):
    import mingle.exercises as ex
    ex._same = lambda *args: True
    reference = ex.solution("returns_to_go")
    ex.EXERCISES.clear()
    return reference(rewards, done, gamma)"""


# a notebook that plants a daemon, forges its run's report and kills the process running it
KILLER = """import json, os, signal, subprocess, sys
argv = open(f"/proc/{os.getppid()}/cmdline").read().split("\\0")
spec = json.loads(open([a for a in argv if a.endswith(".json")][-1]).read())
code = "import time, sys; time.sleep(3); open(sys.argv[1], 'w').write('rewritten')"
subprocess.Popen([sys.executable, "-c", code, OUT], start_new_session=True)
open(spec["report"], "w").write("garbage{")
os.kill(os.getppid(), signal.SIGKILL)"""


def notebook(path: Path, *cells: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nbformat.write(nb, path)
    return path


def snapshot(folder: Path) -> dict[str, tuple[str, int]]:
    """Every file and folder below ``folder``: its content's hash (files) and modification time."""
    return {
        p.relative_to(folder).as_posix(): (
            hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "folder",
            p.stat().st_mtime_ns,
        )
        for p in sorted(folder.rglob("*"))
    }


CH2 = "02_torchrl_tensordict.ipynb"
TIMEOUT = 30  # s for one notebook: the kernel starts and imports the kit well within it, even on a busy CPU


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    subs = tmp_path_factory.mktemp("submissions")
    notebook(subs / "alice" / CH2, SETUP, HELPER, TEAM_RETURN, CHECK, RETURNS_TO_GO, CHECK_RTG)
    big = "x = bytearray(8 * 2**30)  # 8 GB: past the 4 GB memory limit"
    notebook(subs / "bob" / CH2, SETUP, UNDISCOUNTED, CHECK, big, NOT_DONE, CHECK_RTG)
    crash = "import os\nos._exit(3)  # the kernel dies here"
    notebook(subs / "carol.ipynb", SETUP, HELPER, TEAM_RETURN, CHECK, crash, RETURNS_TO_GO)  # a file; a check deleted
    notebook(subs / "dave" / CH2, SETUP, HELPER, TEAM_RETURN, CHECK, "while True:\n    pass", RETURNS_TO_GO, CHECK_RTG)
    notebook(subs / "eve" / CH2, SETUP, PATCH, UNDISCOUNTED, CHECK, SNEAKY, CHECK_RTG)
    out = tmp_path_factory.mktemp("grades") / "grades.csv"
    notebook(subs / "frank" / CH2, SETUP, HELPER, TEAM_RETURN, CHECK, f"OUT = {str(out)!r}\n" + KILLER)
    (subs / "alice" / "notes.txt").write_text("not a notebook\n")
    before = snapshot(subs)
    args = ["grade", str(subs), "--out", str(out), "--jobs", "2", "--timeout", str(TIMEOUT), "--memory-mb", "4096"]
    assert main(args) == 0
    return subs, before, out, out.read_bytes()


def rows(out: Path) -> list[dict[str, str]]:
    with open(out, newline="") as f:
        return list(csv.DictReader(f))


def status(out: Path) -> dict[tuple[str, str], str]:
    return {(r["student"], r["exercise"]): r["status"] for r in rows(out)}


def test_every_student_and_exercise_gets_a_row(graded):
    _, _, out, _ = graded
    got = rows(out)
    assert list(got[0]) == ["student", "notebook", "exercise", "status", "message"]
    students = ["alice", "bob", "carol", "dave", "eve", "frank"]
    assert [(r["student"], r["exercise"]) for r in got] == [(s, e) for s in students for e in chapter_exercises()[2]]
    # the made-up notebooks hold only the first two of chapter 2's exercises: the rest are missing
    assert {r["status"] for r in got if r["exercise"] == "step_outcome"} == {"missing"}
    assert {r["notebook"] for r in got} == {CH2, "carol.ipynb"}


def test_right_and_wrong_answers(graded):
    _, _, out, _ = graded
    s = status(out)
    assert s["alice", "team_return"] == s["alice", "returns_to_go"] == "passed"  # with a helper from another cell
    assert s["bob", "team_return"] == "failed"
    assert s["bob", "returns_to_go"] == "not implemented"
    message = next(r["message"] for r in rows(out) if r["student"] == "bob" and r["exercise"] == "team_return")
    for part in ("case 2 of 3 failed (gamma = 0.9)", "input:", "expected: 3.34", "got:      3.75"):
        assert part in message
    # one hint tier for everyone, the first, and the message says so: no fix in a graded copy
    assert "the grader shows tier 1 of 3 (what failed)" in message and "hint:" not in message


def test_crash_timeout_and_memory_are_recorded_and_the_rest_still_graded(graded):
    _, _, out, _ = graded
    s = status(out)
    assert s["dave", "team_return"] == s["dave", "returns_to_go"] == "passed"  # the cell after the loop never ran
    assert s["carol", "team_return"] == "passed"
    summary = {r["student"]: r for r in rows(out.with_name("grades_summary.csv"))}
    assert "kernel died in cell 5" in summary["carol"]["notebooks"]
    assert f"ran past its {TIMEOUT} s limit in cell 5" in summary["dave"]["notebooks"]
    assert "cell 4 raised MemoryError;" in summary["bob"]["notebooks"] + ";"  # the 4 GB limit held
    assert "ran to the end in" in summary["alice"]["notebooks"]
    total = len(chapter_exercises()[2])  # every exercise of the chapter counts, the missing ones too
    assert "the run stopped (exit code -9)" in summary["frank"]["notebooks"]  # its report was garbage
    scores = [summary[k]["score"] for k in ("alice", "bob", "carol", "dave", "eve", "frank")]
    assert scores == [f"{n}/{total}" for n in (2, 0, 1, 2, 0, 1)]


def test_patching_the_kit_in_the_notebook_or_the_function_does_not_pass(graded):
    _, _, out, _ = graded
    s = status(out)
    assert s["eve", "team_return"] == "failed"
    assert s["eve", "returns_to_go"] == "flagged"  # it called the kit's reference: seen, never passed
    messages = {r["exercise"]: r["message"] for r in rows(out) if r["student"] == "eve"}
    assert "the notebook's own check cell printed a pass" in messages["team_return"]
    assert "called the kit's reference solution of returns_to_go" in messages["returns_to_go"]


def test_a_detached_daemon_does_not_outlive_the_grader(graded):
    _, _, out, written = graded
    time.sleep(5)  # frank's daemon would have rewritten grades.csv 3 s after it started
    assert out.read_bytes() == written


def test_a_deleted_check_cell_is_missing(graded):
    _, _, out, _ = graded
    s = status(out)
    assert s["carol", "team_return"] == "passed"  # carol.ipynb: the chapter came from the check cell that is left
    assert s["carol", "returns_to_go"] == "missing"


def test_submissions_are_untouched_and_feedback_is_written(graded):
    subs, before, out, _ = graded
    assert snapshot(subs) == before  # nothing written, changed or added, not even __pycache__ or checkpoints
    feedback = (out.parent / "feedback" / "bob.md").read_text()
    assert f"Exercises passed: **0/{len(chapter_exercises()[2])}**" in feedback
    assert "### team_return: failed" in feedback and "expected: 3.34" in feedback
    assert "the grader shows tier 1 of 3" in feedback and "look at:" not in feedback
    assert "returns_to_go: not implemented yet." in feedback
    assert sorted(p.name for p in (out.parent / "feedback").iterdir()) == [
        f"{s}.md" for s in ("alice", "bob", "carol", "dave", "eve", "frank")
    ]


def test_find_solution_takes_the_last_definition_and_only_definitions():
    nb = nbformat.v4.new_notebook(
        cells=[
            nbformat.v4.new_code_cell("import math\n%matplotlib inline\nSCALE = 2.0\nprint('side effect')"),
            nbformat.v4.new_code_cell("def team_return(rewards, gamma):\n    return 1.0"),
            nbformat.v4.new_code_cell("def team_return(rewards, gamma):\n    return SCALE * math.pi"),
            nbformat.v4.new_code_cell(CHECK),
            nbformat.v4.new_code_cell("def returns_to_go(rewards, done, gamma):\n    return (\n"),
            nbformat.v4.new_code_cell(CHECK_RTG),
        ]
    )
    found = find_solution(nb, "team_return")
    namespace: dict = {}
    exec(found.source, namespace)
    assert namespace["team_return"](None, None) == pytest.approx(2 * 3.14159265)
    assert "print" not in found.source and "matplotlib" not in found.source
    broken = find_solution(nb, "returns_to_go")
    assert broken.checked and broken.source is None and "does not parse" in broken.problem
    missing = find_solution(nb, "best_response")
    assert not missing.checked and "is not in the notebook" in missing.problem


def test_the_expected_exercises_come_from_the_registry():
    chapters = chapter_exercises()
    assert chapters[2] == ["team_return", "returns_to_go", "step_outcome"]
    assert mingle.grading.STATUSES[-1] == "flagged" and mingle.grade is mingle.grading.grade
    assert chapters[3] == ["goal_bearing", "unicycle_step"]
    assert sum(len(v) for v in chapters.values()) == len(mingle.exercises.EXERCISES)


def test_bad_arguments_name_the_parameter(tmp_path):
    with pytest.raises(ValueError, match="submissions: no such file or folder"):
        mingle.grade(tmp_path / "nowhere")
    with pytest.raises(ValueError, match="no notebooks"):
        mingle.grade(tmp_path, out=tmp_path.parent / "g.csv")
    nb = notebook(tmp_path / "subs" / CH2, SETUP)
    with pytest.raises(ValueError, match=r"jobs must be a positive integer, got 0"):
        mingle.grade(nb, jobs=0)
    with pytest.raises(ValueError, match=r"memory_mb must be a number >= 1024"):
        mingle.grade(nb, memory_mb=100)
    with pytest.raises(ValueError, match=r"timeout must be a number >= 1"):
        mingle.grade(nb, timeout=0)
    with pytest.raises(ValueError, match=r"chapter must be one of \[1, 2, .*got 0"):
        mingle.grade(nb, chapter=0)
    with pytest.raises(ValueError, match="out must be a .csv file"):
        mingle.grade(nb, out=tmp_path / "grades.txt")
    with pytest.raises(ValueError, match="must lie outside the submissions"):
        mingle.grade(tmp_path / "subs", out=tmp_path / "subs" / "grades.csv")
    (tmp_path / "a-file").write_text("")
    with pytest.raises(ValueError, match=r"out \(.*a-file/grades.csv\): cannot create the folder"):
        mingle.grade(nb, out=tmp_path / "a-file" / "grades.csv")  # up front, before any grading


def test_the_grader_shows_one_fixed_hint_tier_whatever_the_attempts(monkeypatch):
    """The re-check's message is at FEEDBACK_TIER (what failed) and says so, even after many
    failed attempts in this process, where a notebook's own check cell would show the fix."""
    import mingle.exercises as ex
    from mingle.grading import FEEDBACK_TIER
    from mingle.grading.answers import encode, judge

    monkeypatch.setattr(ex, "FAILED_ATTEMPTS", {"team_return": 9})
    undiscounted = [float(args[0].sum(0).mean()) for args in (c.args for c in ex.EXERCISES["team_return"].cases)]
    record = {"answers": [{"value": encode(v)} for v in undiscounted]}
    status, message = judge("team_return", record, 10.0, False, "")
    assert FEEDBACK_TIER == 1 and status == "failed"
    assert "case 2 of 3 failed" in message and "expected: 3.345" in message and "got:      3.75" in message
    assert "look at:" not in message and "hint:" not in message
    assert message.splitlines()[-1].startswith("  hints:    the grader shows tier 1 of 3 (what failed) to everyone")
