"""What grading produces: rows, notebook runs, the grades; and the errors that stop it."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

STATUSES = ("passed", "failed", "not implemented", "error", "missing", "flagged")
# The hint tier (of mingle.exercises.TIERS) that every failed exercise's feedback shows: the
# first, what failed, the same for every student whatever their attempts in the notebook.
FEEDBACK_TIER = 1


@dataclass(frozen=True)
class GradeRow:
    """One exercise of one student's notebook."""

    student: str
    notebook: str
    exercise: str
    status: str
    message: str


@dataclass(frozen=True)
class NotebookRun:
    """How a notebook's run ended: ``outcome`` is "ok", "error", "timeout", "died" or "not run"."""

    student: str
    notebook: str
    outcome: str
    detail: str
    seconds: float


@dataclass
class Grades:
    """What :func:`mingle.grading.grade` wrote: the rows of ``grades.csv``, each notebook's run, the paths."""

    rows: list[GradeRow]
    runs: list[NotebookRun]
    csv: Path
    summary_csv: Path
    feedback: Path
    scores: dict[str, tuple[int, int]] = field(default_factory=dict)


class KitModified(RuntimeError):
    """A submission changed the kit's own files while it was graded."""


class GraderUnavailable(RuntimeError):
    """This Python cannot grade (a package that runs notebooks is missing): nothing was graded."""
