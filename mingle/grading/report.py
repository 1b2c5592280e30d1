"""Writing the grades: ``grades.csv``, its summary and one feedback file per student."""

from __future__ import annotations

import csv
import hashlib
import re

from .records import Grades, NotebookRun


def run_text(run: NotebookRun) -> str:
    """How a notebook ran, in words."""
    if run.outcome == "ok":
        return f"ran to the end in {run.seconds:.0f} s"
    return {"error": "ran to the end; ", "timeout": "stopped: ", "died": "stopped: "}.get(run.outcome, "") + run.detail


def feedback_name(student: str) -> str:
    """The feedback file's name: the student's name in safe characters, made unique when any was replaced.

    >>> feedback_name("alice"), feedback_name("Josä") != feedback_name("Josö")
    ('alice.md', True)
    """
    safe = re.sub(r"[^A-Za-z0-9._-]", "_", student).lstrip(".") or "student"
    if safe != student:  # "Josä" and "Josö" are both "Jos_": the hash keeps them apart
        safe += "-" + hashlib.sha256(student.encode()).hexdigest()[:8]
    return f"{safe}.md"


def write(grades: Grades) -> None:
    """Write every file of ``grades``."""
    grades.csv.parent.mkdir(parents=True, exist_ok=True)
    with open(grades.csv, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["student", "notebook", "exercise", "status", "message"])
        for r in grades.rows:
            writer.writerow([r.student, r.notebook, r.exercise, r.status, r.message])
    with open(grades.summary_csv, "w", newline="") as f:
        writer = csv.writer(f)
        writer.writerow(["student", "passed", "total", "score", "notebooks"])
        for student, (passed, total) in grades.scores.items():
            runs = "; ".join(
                f"{run.notebook or '(none)'}: {run_text(run)}" for run in grades.runs if run.student == student
            )
            writer.writerow([student, passed, total, f"{passed}/{total}", runs])
    grades.feedback.mkdir(parents=True, exist_ok=True)
    for student, (passed, total) in grades.scores.items():
        lines = [f"# Feedback for {student}", "", f"Exercises passed: **{passed}/{total}**", ""]
        for run in (r for r in grades.runs if r.student == student):
            lines += [f"## {run.notebook or '(no notebook)'}", "", f"The notebook {run_text(run)}.", ""]
            for r in (r for r in grades.rows if r.student == student and r.notebook == run.notebook):
                lines += [f"### {r.exercise}: {r.status}", "", "```text", r.message, "```", ""]
        (grades.feedback / feedback_name(student)).write_text("\n".join(lines))
