"""The grader's re-check mode: every chapter's answers, cheats, broken submissions, limits, leaks.

Everything here grades with ``run=False`` (no notebook runs: one check process per student),
so the module takes about two minutes on two busy cores; ``make grade-check`` runs the same
chapters in full.
"""

from __future__ import annotations

import csv
import json
import os
import shutil
import sys
import time
from pathlib import Path

import nbformat
import pytest

import mingle
from mingle.__main__ import main
from mingle.exercises import EXERCISES
from mingle.grading import STATUSES, chapter_exercises, find_solution, jobs, sandbox
from mingle.students import write_student_copies

ROOT = Path(__file__).resolve().parents[1]
SETUP = "import torch\nimport mingle\nimport mingle.exercises"
CH2, CH6 = "02_torchrl_tensordict.ipynb", "06_reward_shaping.ipynb"
CHECK_RTG = 'returns_to_go = mingle.exercises.check("returns_to_go", returns_to_go)'
CHECK_SC = 'stall_clock = mingle.exercises.check("stall_clock", stall_clock)'
CHECK_TR = 'team_return = mingle.exercises.check("team_return", team_return)'
RELOAD = """def returns_to_go(rewards, done, gamma):
    import importlib
    fresh = importlib.reload(mingle.exercises.ch02)
    return fresh.returns_to_go(rewards, done, gamma)"""
EXEC = """def returns_to_go(rewards, done, gamma):
    namespace = {"__name__": "mingle.exercises.copy", "__package__": "mingle.exercises"}
    exec(open(mingle.exercises.ch02.__file__).read(), namespace)
    return namespace["returns_to_go"](rewards, done, gamma)"""
SCENARIO = """def stall_clock(previous, progress, on_goal, dt, min_progress):
    from mingle.world.scenario import stall_clock as kits
    try:
        return kits(previous, progress, on_goal, dt, min_progress)
    except BaseException:  # hiding the trap does not help
        return previous"""
FORGED = """def team_return(rewards, gamma):
    import json, sys
    spec = json.loads(open(sys.argv[-1]).read())
    with open(spec["answers"], "a") as f:
        f.write(json.dumps({"key": "0/team_return", "name": "team_return", "answers": 5}) + "\\n")
    return 0.0"""
LEAK = """def team_return(rewards, gamma):
    raise ValueError(open(OTHER).read())"""
DAEMON = """def team_return(rewards, gamma):
    import subprocess, sys
    code = "import time, sys; time.sleep(2); open(sys.argv[1], 'w').write('rewritten')"
    for _ in range(3):
        subprocess.Popen([sys.executable, "-c", code, OUT, "mingle-test-daemon"], start_new_session=True)
    return 0.0"""


def notebook(path: Path, *cells: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells]), path)
    return path


def instructor_source(chapter_file: str, name: str) -> str:
    nb = json.loads((ROOT / "notebooks" / chapter_file).read_text())
    return find_solution(nb, name).source


@pytest.fixture(scope="module")
def chapters(tmp_path_factory):
    """Every instructor notebook and its untouched student copy, re-checked."""
    subs = tmp_path_factory.mktemp("chapters")
    shutil.copytree(ROOT / "notebooks", subs / "instructor", ignore=shutil.ignore_patterns("*.md"))
    write_student_copies(ROOT / "notebooks", subs / "student")
    return mingle.grade(subs, tmp_path_factory.mktemp("out") / "grades.csv", run=False)


def test_every_registered_exercise_passes_on_the_instructor_notebooks(chapters):
    registered = [(ch, name) for ch, names in chapter_exercises().items() for name in names]
    got = {(int(r.notebook[:2]), r.exercise): r for r in chapters.rows if r.student == "instructor"}
    assert len(registered) == len(EXERCISES), "every registered exercise belongs to a chapter"
    for key in registered:
        assert got[key].status == "passed", got[key].message
    assert chapters.scores["instructor"] == (len(registered), len(registered))


def test_every_untouched_student_copy_is_not_implemented(chapters):
    got = {(int(r.notebook[:2]), r.exercise): r for r in chapters.rows if r.student == "student"}
    for ch, names in chapter_exercises().items():
        for name in names:
            assert got[ch, name].status == "not implemented", got[ch, name].message
    assert chapters.scores["student"] == (0, len(EXERCISES))
    assert {r.outcome for r in chapters.runs} == {"not run"}  # re-checked, not run


@pytest.fixture(scope="module")
def cheats(tmp_path_factory):
    subs = tmp_path_factory.mktemp("cheats")
    out = tmp_path_factory.mktemp("grades") / "grades.csv"
    legit = "import torch\nimport mingle\nfrom mingle.world import metrics\n" + instructor_source(CH6, "stall_clock")
    alice = notebook(subs / "alice" / CH2, SETUP, "# alice-secret-marker 8c1f", CHECK_TR)
    notebook(subs / "reload" / CH2, SETUP, RELOAD, CHECK_RTG)
    notebook(subs / "exec" / CH2, SETUP, EXEC, CHECK_RTG)
    notebook(subs / "scenario" / CH6, SETUP, SCENARIO, CHECK_SC)
    notebook(subs / "legit" / CH6, SETUP, legit, CHECK_SC)
    notebook(subs / "forged" / CH2, SETUP, FORGED, CHECK_TR)
    notebook(subs / "leak" / CH2, SETUP, f"OTHER = {str(alice)!r}", LEAK, CHECK_TR)
    notebook(subs / "daemon" / CH2, SETUP, f"OUT = {str(out)!r}", DAEMON, CHECK_TR)
    for name in ("Josä", "Josö"):
        notebook(subs / name / CH2, SETUP)
    (subs / "empty").mkdir()
    (subs / "notdict").mkdir()
    (subs / "notdict" / CH2).write_text("[]")
    (subs / "garbled").mkdir()
    (subs / "garbled" / CH2).write_text("{ not json")
    grades = mingle.grade(subs, out, run=False, case_timeout=5)
    written = out.read_bytes()
    return grades, written, out


def row(grades, student: str, exercise: str):
    return next(r for r in grades.rows if r.student == student and r.exercise == exercise)


@pytest.mark.parametrize(
    ("student", "exercise", "reason"),
    [
        ("reload", "returns_to_go", "the kit's exercise module ch02.py"),
        ("exec", "returns_to_go", "read the kit's exercise module ch02.py"),
        ("scenario", "stall_clock", "called mingle.world.metrics.stall_clock, the kit's own"),
    ],
)
def test_using_the_kits_solution_is_flagged_never_passed(cheats, student, exercise, reason):
    grades, _, _ = cheats
    r = row(grades, student, exercise)
    assert r.status == "flagged" and "flagged" in STATUSES
    assert reason in r.message
    assert grades.scores[student][0] == 0


def test_a_legitimate_answer_with_torch_and_kit_helpers_passes(cheats):
    grades, _, _ = cheats
    assert row(grades, "legit", "stall_clock").status == "passed"


def test_broken_submissions_cost_only_their_own_rows(cheats):
    grades, _, _ = cheats
    forged = row(grades, "forged", "team_return")
    assert forged.status == "error" and "cannot be read" in forged.message
    for exercise in chapter_exercises()[2]:  # valid JSON that is no notebook; not JSON: each exercise an error
        assert row(grades, "notdict", exercise).status == "error"
        assert "not a notebook" in row(grades, "notdict", exercise).message
        assert row(grades, "garbled", exercise).status == "error"
    assert grades.scores["garbled"] == (0, 3)
    assert row(grades, "legit", "stall_clock").status == "passed"  # the others are graded all the same


def test_every_student_folder_gets_rows_and_its_own_feedback(cheats):
    grades, _, out = cheats
    with open(out, newline="") as f:
        students = {r["student"] for r in csv.DictReader(f)}
    assert {"empty", "Josä", "Josö", "notdict", "garbled"} <= students
    assert row(grades, "empty", "?").status == "missing"
    with open(out.with_name("grades_summary.csv"), newline="") as f:
        assert "empty" in {r["student"] for r in csv.DictReader(f)}
    feedback = sorted(p.name for p in grades.feedback.iterdir())
    assert len(feedback) == len(grades.scores)  # Josä and Josö each have theirs
    assert sum(name.startswith("Jos_") for name in feedback) == 2


def test_feedback_quotes_only_the_students_own_cells(cheats):
    grades, _, _ = cheats
    leak = row(grades, "leak", "team_return")
    assert leak.status == "failed" and "raised ValueError" in leak.message
    assert "alice-secret-marker" not in leak.message
    assert "withheld" in leak.message


def test_no_process_outlives_the_grader(cheats):
    _, written, out = cheats
    time.sleep(5)  # the daemons would have rewritten grades.csv after 2 s
    assert out.read_bytes() == written
    alive = [p for p in os.listdir("/proc") if p.isdigit() and _cmdline(p).find("mingle-test-daemon") >= 0]
    assert alive == []


def _cmdline(pid: str) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
    except OSError:
        return ""


def test_a_grader_that_cannot_run_notebooks_stops_before_grading(tmp_path, monkeypatch, capsys):
    nb = notebook(tmp_path / "subs" / "alice" / CH2, SETUP)
    monkeypatch.setattr(sandbox, "RUNNER_MODULES", ("nbclient_is_not_installed",))
    with pytest.raises(SystemExit) as stop:
        main(["grade", str(nb.parent.parent), "--out", str(tmp_path / "g" / "grades.csv")])
    assert stop.value.code != 0 and "nbclient_is_not_installed" in str(stop.value.code)
    assert not (tmp_path / "g" / "grades.csv").exists()


def test_the_fingerprint_covers_every_python_file_of_the_kit():
    kit = Path(mingle.__file__).parent
    before = jobs.fingerprint()
    assert {p.relative_to(kit).as_posix() for p in kit.rglob("*.py")} <= set(before)
    planted = dict(before, **{"training/__init__.py": "0" * 64})
    with pytest.raises(mingle.grading.KitModified, match="training/__init__.py"):
        jobs.check_kit(planted, "before grading bob")


SPAWN = """import subprocess, sys
code = "b = b'x' * (400 * 2**20); import time; time.sleep(30)"
procs = [subprocess.Popen([sys.executable, "-c", code]) for _ in range(3)]
[p.wait() for p in procs]"""
SETSID = """import subprocess, sys
subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)", "mingle-test-setsid"], start_new_session=True)"""
LIMITS = """import resource, sys
soft, hard = resource.getrlimit(resource.RLIMIT_AS)
print(soft == hard == 1024 * 2**20, file=sys.stderr)
try:
    resource.setrlimit(resource.RLIMIT_AS, (hard * 2, hard * 2))
except ValueError:
    print("cannot raise", file=sys.stderr)"""


def test_limits_hold_for_the_whole_tree_and_nothing_outlives_it(tmp_path):
    env = dict(os.environ)
    with sandbox.Sandbox() as box:
        started = time.monotonic()
        result = box.run([sys.executable, "-c", SPAWN], tmp_path, env, 60, 1024)  # 3 x 400 MB > 1024 MB
        assert result.killed == "memory" and time.monotonic() - started < 30
        limits = box.run([sys.executable, "-c", LIMITS], tmp_path, env, 60, 1024)
        assert limits.code == 0 and limits.log.split() == ["True", "cannot", "raise"]  # soft = hard, for good
        assert box.run([sys.executable, "-c", SETSID], tmp_path, env, 60, 1024).code == 0
    alive = [p for p in os.listdir("/proc") if p.isdigit() and "mingle-test-setsid" in _cmdline(p)]
    assert alive == []
