"""Grading students' notebooks: run each one, re-check every exercise in a clean process.

``mingle.grade("submissions", out="grades/grades.csv")`` (or ``python -m mingle grade
submissions --out grades/grades.csv``) grades a folder with one entry per student: a
subfolder of notebooks, or a single ``.ipynb`` file. For every notebook it

1. runs a copy (in a temporary folder) in a fresh Jupyter kernel in fast mode
   (``MINGLE_FAST=1 MINGLE_STATIC=1``), under a time limit for the whole notebook and a
   memory limit for all its processes together, and records how the run ended: to the end,
   with an error in a cell, past its time limit, or with the kernel dead (``run=False``
   skips this: the re-check of the answers as handed in);
2. takes the exercises the chapter should hold from the kit's registry
   (``mingle.exercises.EXERCISES``, by the module ``chNN`` that registered them), not from
   the notebook, so a deleted check cell is an exercise "missing";
3. reads each exercise's function out of the notebook's cells (the last ``def NAME`` before
   the check cell, with the imports, functions, classes and literal constants defined
   before it) and runs it on the exercise's cases in a separate process; that process only
   records the answers, and this one compares them with the reference solution through the
   kit's own :func:`mingle.exercises.assess`. An answer that reaches for the kit's own
   solution (reloads, executes or reads an exercise module, calls the reference or the
   kit's or TorchRL's counterpart) is ``flagged``, never ``passed``.

It writes ``grades.csv`` (one row per student, notebook and exercise: ``student, notebook,
exercise, status, message`` with a status of :data:`STATUSES`), ``grades_summary.csv`` (per
student: passed, total, score, how each notebook ran) and ``feedback/<student>.md`` (every
check's message: input, expected, got; only text of the student's own cells is quoted). A
failure's feedback shows one fixed hint tier, :data:`FEEDBACK_TIER` (the first: what failed),
and says so: the tiers a notebook's check cell adds on later attempts (where to look, the
fix) are for the student working, not for the graded copy. Nothing under the submissions folder is written.

The limits guard against runaway loops and memory, not against a hostile student: a
notebook runs as the grading user. Grade inside the Docker image, with the submissions
mounted read-only and no network (see the instructors' page). As a last guard, grading
stops before the next student if any Python file of the kit changed.

Example::

    grades = mingle.grade("submissions", out="grades/grades.csv", jobs=2, timeout=600)
    print(grades.scores)  # {"alice": (3, 3), "bob": (1, 3)}
"""

from __future__ import annotations

import os
import re
from collections.abc import Callable
from pathlib import Path

from . import jobs as _jobs
from . import report as _report
from . import sandbox as _sandbox
from .notebooks import Solution, find_solution
from .records import FEEDBACK_TIER, STATUSES, GradeRow, GraderUnavailable, Grades, KitModified, NotebookRun

__all__ = [
    "FEEDBACK_TIER",
    "STATUSES",
    "GradeRow",
    "GraderUnavailable",
    "Grades",
    "KitModified",
    "NotebookRun",
    "Solution",
    "chapter_exercises",
    "find_solution",
    "grade",
]


def _worker(argv: list[str]) -> None:
    """The child processes' entry point (what :data:`sandbox.BOOT` imports)."""
    _sandbox.worker(argv)


def chapter_exercises() -> dict[int, list[str]]:
    """The exercises of each chapter, from the kit's registry: ``{2: ["team_return", "returns_to_go"], ...}``."""
    from ..exercises import CHAPTER_OF, EXERCISES

    chapters: dict[int, list[str]] = {}
    for name in EXERCISES:
        m = re.fullmatch(r"mingle\.exercises\.ch(\d+)", CHAPTER_OF[name])
        if m:
            chapters.setdefault(int(m.group(1)), []).append(name)
    return chapters


def grade(
    submissions: str | Path,
    out: str | Path = "grades.csv",
    *,
    jobs: int = 1,
    timeout: float = 600.0,
    memory_mb: int = 6144,
    case_timeout: float = 10.0,
    chapter: int | None = None,
    feedback: str | Path | None = None,
    progress: Callable[[NotebookRun], None] | None = None,
    run: bool = True,
) -> Grades:
    """Grade every student's notebooks in ``submissions``; write ``out``, its summary and feedback files.

    Args:
        submissions: a folder with one subfolder (its ``.ipynb`` files) or ``.ipynb`` file per
            student, or a single notebook. Never written to: everything runs on copies.
        out: the grades CSV; ``<stem>_summary.csv`` is written beside it.
        jobs: notebooks (students, with ``run=False``) graded at the same time.
        timeout: seconds for one notebook's whole run (fast mode).
        memory_mb: memory of each job: the address-space limit of each of its processes and
            the limit of their resident memory together.
        case_timeout: seconds for one call of a student's function in the re-check.
        chapter: the chapter every notebook belongs to; by default a notebook's file name
            (``NN_...ipynb``) or its check cells tell.
        feedback: folder for ``<student>.md`` (default: ``feedback/`` beside ``out``).
        progress: called with each notebook's run as it finishes.
        run: False re-checks the answers as handed in, without running the notebooks: one
            check process per student, seconds instead of minutes (CI; a notebook's own
            pass is then what it printed when the student ran it).

    Raises:
        GraderUnavailable: this Python cannot run notebooks (before anything is graded).
        KitModified: a file of the kit changed during grading.

    Example::

        grades = mingle.grade("submissions", out="grades/grades.csv", jobs=2)
        grades.scores["alice"]  # (passed, total)
    """
    submissions, out, feedback, known = _check_grade_args(
        submissions, out, feedback, jobs, timeout, memory_mb, case_timeout, chapter
    )
    problem = _sandbox.runner_problem(_sandbox.RUNNER_MODULES if run else ("nbformat", "IPython"))
    if problem:
        raise GraderUnavailable(f"cannot grade: {problem}; install the kit's dependencies (pip install -e .)")
    options = _jobs.Options(
        float(timeout), int(memory_mb), float(case_timeout), max(1, (os.cpu_count() or 1) // jobs), run
    )
    plans = [_jobs.plan(job, chapter, known) for job in _jobs.find_jobs(submissions)]
    batches: list[list[_jobs.Plan]] = []
    for p in plans:  # re-checking: one batch, one check process, per student
        if not run and batches and batches[-1][0].job.student == p.job.student:
            batches[-1].append(p)
        else:
            batches.append([p])
    results = [one for batch in _jobs.run_batches(batches, jobs, options, progress) for one in batch]
    rows = [row for rows, _ in results for row in rows]
    grades = Grades(rows, [r for _, r in results], out, out.with_name(f"{out.stem}_summary.csv"), feedback)
    for student in dict.fromkeys(p.job.student for p in plans):
        mine = [r for r in rows if r.student == student and r.exercise != "?"]
        grades.scores[student] = (sum(r.status == "passed" for r in mine), len(mine))
    _report.write(grades)
    return grades


def _positive(name: str, value: float, minimum: float, unit: str = "") -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or value < minimum:
        raise ValueError(f"{name} must be a number >= {minimum:g}{unit}, got {value!r}")


def _check_grade_args(submissions, out, feedback, jobs, timeout, memory_mb, case_timeout, chapter):
    """:func:`grade`'s arguments checked, as (submissions, out, feedback, chapters' exercises)."""
    submissions = Path(submissions)
    if not submissions.exists():
        raise ValueError(f"submissions: no such file or folder: {submissions}")
    if not isinstance(jobs, int) or isinstance(jobs, bool) or jobs < 1:
        raise ValueError(f"jobs must be a positive integer, got {jobs!r}")
    _positive("timeout", timeout, 1, " s")
    _positive("case_timeout", case_timeout, 0.1, " s")
    _positive("memory_mb", memory_mb, 1024, " MB (a kernel that imports torch needs about 2 GB)")
    known = chapter_exercises()
    if chapter is not None and chapter not in known:
        raise ValueError(f"chapter must be one of {sorted(known)} (chapters with exercises), got {chapter!r}")
    out = Path(out)
    if out.suffix != ".csv":
        raise ValueError(f"out must be a .csv file, got {out}")
    feedback = Path(feedback) if feedback is not None else out.parent / "feedback"
    base = submissions.resolve() if submissions.is_dir() else submissions.resolve().parent
    for name, path in (("out", out), ("feedback", feedback)):
        if path.resolve().is_relative_to(base):
            raise ValueError(f"{name} ({path}) must lie outside the submissions ({base}): they are never written to")
    _writable_folder("out", out.parent, out)
    _writable_folder("feedback", feedback, feedback)
    return submissions, out, feedback, known


def _writable_folder(name: str, folder: Path, given: Path) -> None:
    """Create ``folder`` now, so a path that cannot be written fails before the grading, not after it."""
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ValueError(f"{name} ({given}): cannot create the folder {folder}: {err.strerror or err}") from err
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{name} ({given}): the folder {folder} is not writable")
    if name == "out" and given.is_dir():
        raise ValueError(f"out ({given}) is a folder, not a .csv file")
