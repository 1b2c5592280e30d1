"""Release check of the grader: the instructor's chapters and their untouched student copies, graded.

    python tools/grade_check.py [--recheck] [--jobs N]     (make grade-check)

Every registered exercise must pass on the instructor's notebooks and be "not implemented"
on the student copies, with each notebook run in full (fast mode) unless ``--recheck``.
Prints the wall time; exits 1 with the rows that differ. ``--record`` writes the wall time (in
all and per notebook) to ``mingle/results/grade_check.json``: run it alone on the machine.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

import mingle  # noqa: E402
from mingle.grading import chapter_exercises  # noqa: E402
from mingle.students import write_student_copies  # noqa: E402

WANTED = {"instructor": "passed", "student": "not implemented"}


def record(mode: str, args: argparse.Namespace, wall: float, runs: list, ok: bool) -> None:
    """The check's wall time, in all and per notebook, with the machine and commit."""
    from mingle.judging.results import git_commit, machine  # the provenance every results file carries

    out = {
        "command": f"python tools/grade_check.py --jobs {args.jobs}" + (" --recheck" if args.recheck else ""),
        "commit": git_commit(),
        "machine": machine(),
        "conditions": args.conditions,
        "mode": mode,
        "passed": ok,
        "wall_s": wall,
        "notebooks": [{"student": r.student, "notebook": r.notebook, "seconds": r.seconds} for r in runs],
    }
    path = ROOT / "mingle" / "results" / "grade_check.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--recheck", action="store_true", help="re-check only, without running the notebooks")
    parser.add_argument("--jobs", type=int, default=1)
    parser.add_argument("--timeout", type=float, default=600.0)
    parser.add_argument("--record", action="store_true", help="write mingle/results/grade_check.json")
    parser.add_argument("--conditions", default="not stated", help="what else ran on the machine")
    args = parser.parse_args(argv)
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="grade-check-") as tmp:
        subs = Path(tmp) / "subs"
        (subs / "instructor").mkdir(parents=True)
        for nb in sorted((ROOT / "notebooks").glob("*.ipynb")):
            shutil.copy(nb, subs / "instructor" / nb.name)
        write_student_copies(ROOT / "notebooks", subs / "student")
        grades = mingle.grade(
            subs, Path(tmp) / "grades" / "grades.csv", jobs=args.jobs, timeout=args.timeout, run=not args.recheck
        )
    wrong = [r for r in grades.rows if r.exercise != "?" and r.status != WANTED[r.student]]
    total = sum(len(v) for v in chapter_exercises().values())
    for student, (passed, n) in grades.scores.items():
        print(f"{student}: {passed}/{n} passed (of {total} registered exercises)")
    for r in wrong:
        print(f"WRONG {r.student}/{r.notebook} {r.exercise}: {r.status}\n{r.message}")
    for run in grades.runs:
        print(f"  {run.student}/{run.notebook}: {run.outcome} ({run.seconds:.0f} s) {run.detail}")
    mode = "re-check only" if args.recheck else "full run"
    wall = time.monotonic() - started
    print(f"grade-check ({mode}, jobs={args.jobs}): {wall:.0f} s")
    if args.record:
        record(mode, args, wall, grades.runs, ok=not wrong)
    return 1 if wrong or any(n != total for _, n in grades.scores.values()) else 0


if __name__ == "__main__":
    sys.exit(main())
