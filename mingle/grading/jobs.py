"""The grading jobs: who handed in what, one job's run and re-check, the kit's fingerprint between jobs."""

from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import stat
import sys
import tempfile
import time
import traceback
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import answers, notebooks, sandbox
from .records import GradeRow, KitModified, NotebookRun

OUTCOMES = ("ok", "error", "timeout", "died")


@dataclass(frozen=True)
class Options:
    """How :func:`mingle.grading.grade` runs each job."""

    timeout: float
    memory_mb: int
    case_timeout: float
    threads: int
    run: bool  # False: re-check the answers without running the notebooks


@dataclass(frozen=True)
class Job:
    """One notebook of one student (``notebook`` None: the student's folder holds none)."""

    student: str
    notebook: Path | None  # inside the submissions
    folder: Path  # what is copied with it: the student's folder, or the notebook alone
    label: str  # the notebook's path within the student's folder


@dataclass(frozen=True)
class Plan:
    """A job with what it must hold: the notebook read, its exercises, why it cannot be graded ("" if it can)."""

    job: Job
    nb: dict | None
    expected: list[str]
    problem: str
    status: str = "error"  # of the rows of a plan with a problem


def find_jobs(submissions: Path) -> list[Job]:
    """One job per notebook; a student's folder without one is a job without a notebook."""

    def notebooks_in(folder: Path) -> list[Path]:
        return sorted(
            p
            for p in folder.rglob("*.ipynb")
            if not any(part.startswith(".") or part == "__pycache__" for part in p.relative_to(folder).parts)
        )

    if submissions.is_file():
        if submissions.suffix != ".ipynb":
            raise ValueError(f"submissions must be a .ipynb file or a folder, got {submissions}")
        return [Job(submissions.stem, submissions, submissions, submissions.name)]
    jobs: list[Job] = []
    seen: dict[str, Path] = {}
    for entry in sorted(submissions.iterdir()):
        if entry.name.startswith(".") or entry.name == "__pycache__":
            continue
        if entry.is_dir():
            found = [Job(entry.name, p, entry, p.relative_to(entry).as_posix()) for p in notebooks_in(entry)]
            student, found = entry.name, found or [Job(entry.name, None, entry, "")]
        elif entry.suffix == ".ipynb":
            student, found = entry.stem, [Job(entry.stem, entry, entry, entry.name)]
        else:
            continue
        if student in seen:
            raise ValueError(f"two submissions for student {student!r}: {seen[student]} and {entry}")
        seen[student] = entry
        jobs.extend(found)
    if not jobs:
        raise ValueError(f"no notebooks (*.ipynb) in {submissions}: one subfolder or .ipynb file per student")
    return jobs


def plan(job: Job, chapter: int | None, known: dict[int, list[str]]) -> Plan:
    """What ``job`` must hold; an unreadable notebook of a known chapter still owes every exercise."""
    if job.notebook is None:
        expected = list(known[chapter]) if chapter is not None else []
        return Plan(job, None, expected, "no notebook (*.ipynb) in the student's folder", "missing")
    nb, problem = notebooks.read_notebook(job.notebook)
    expected, why = notebooks.expected_exercises(nb, job.notebook, chapter, known)
    return Plan(job, nb, expected, problem or why)


def fingerprint() -> dict[str, str]:
    """Hashes of every Python file of the installed kit (sources and bytecode): what a child imports."""
    files = [p for p in sorted(sandbox.KIT.rglob("*")) if p.suffix in (".py", ".pyc", ".pth") and p.is_file()]
    return {p.relative_to(sandbox.KIT).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest() for p in files}


def check_kit(before: dict[str, str], when: str) -> None:
    """Raise :class:`KitModified` if a file of the kit differs from ``before``."""
    now = fingerprint()
    changed = sorted(f for f, h in now.items() if before.get(f) != h) + sorted(set(before) - set(now))
    if changed:
        raise KitModified(
            f"the kit's files changed while grading ({', '.join(changed[:5])}), {when}:"
            " grade inside the read-only Docker image"
        )


def run_batches(
    batches: list[list[Plan]],
    jobs: int,
    options: Options,
    progress: Callable[[NotebookRun], None] | None,
) -> list[list[tuple[list[GradeRow], NotebookRun]]]:
    """Grade every batch, ``jobs`` at a time, checking the kit's files before each and after the last."""
    before = fingerprint()
    with (
        tempfile.TemporaryDirectory(prefix="mingle-grade-") as tmp,
        sandbox.Sandbox() as box,
        ThreadPoolExecutor(jobs) as pool,
    ):

        def one(batch: list[Plan]) -> list[tuple[list[GradeRow], NotebookRun]]:
            check_kit(before, f"before grading {batch[0].job.student}")  # nothing planted reaches the next one
            return _guarded(batch, Path(tmp), options, box)

        futures = [pool.submit(one, batch) for batch in batches]
        results = []
        try:
            for future in futures:
                results.append(future.result())
                for _, run in results[-1]:
                    if progress is not None:
                        progress(run)
            check_kit(before, "after the last notebook")
        except BaseException:
            for other in futures:
                other.cancel()
            raise
    return results


def _guarded(batch: list[Plan], tmp: Path, options: Options, box: sandbox.Sandbox) -> list:
    """:func:`grade_batch`, where a failure of the grader costs this batch's rows, not the class's."""
    try:
        return grade_batch(batch, tmp, options, box)
    except KitModified:
        raise
    except Exception as err:
        traceback.print_exc(file=sys.stderr)  # for the instructor; the student's row names only its kind
        why = f"the grader failed on this notebook ({type(err).__name__}); see the grader's log"
        return [(_rows(p, why), NotebookRun(p.job.student, p.job.label, "died", why, 0.0)) for p in batch]


def _rows(p: Plan, message: str, status: str = "error") -> list[GradeRow]:
    names = p.expected or ["?"]
    return [GradeRow(p.job.student, p.job.label, n, status, message if n == "?" else f"{n}: {message}") for n in names]


def _copy_submission(job: Job, folder: Path) -> None:
    if job.folder.is_dir():
        shutil.copytree(job.folder, folder, symlinks=True, ignore=shutil.ignore_patterns(".git", "__pycache__"))
    else:
        folder.mkdir()
        shutil.copy2(job.folder, folder / job.folder.name)
    for root, dirs, files in os.walk(folder):
        for name in [*dirs, *files]:
            p = Path(root) / name
            if not p.is_symlink():
                p.chmod(p.stat().st_mode | stat.S_IWUSR)


def grade_batch(batch: list[Plan], tmp: Path, options: Options, box: sandbox.Sandbox) -> list:
    """Run (unless re-checking) each notebook of one student, then re-check all their exercises at once."""
    work = Path(tempfile.mkdtemp(dir=tmp, prefix="job-"))
    env = sandbox.child_env(work / "env", options.threads)
    folder = work / "submission"
    _copy_submission(batch[0].job, folder)
    graded, items = [], []
    for k, p in enumerate(batch):
        if p.nb is not None and options.run:
            run, nb = _run_notebook(p, folder / p.job.label, work, env, options, box)
        else:
            why = "re-checked without running it" if p.nb is not None else p.problem
            run, nb = NotebookRun(p.job.student, p.job.label, "not run", why, 0.0), p.nb
        found = {n: notebooks.find_solution(nb, n) for n in p.expected} if nb is not None and not p.problem else {}
        graded.append((p, run, nb, found))
        items += [(f"{k}/{n}", f) for n, f in found.items() if f.source is not None]
    records = collect_answers(items, folder, work, env, options, box)
    return [_judged(p, run, nb, found, k, records, options) for k, (p, run, nb, found) in enumerate(graded)]


def _judged(p: Plan, run: NotebookRun, nb: dict | None, found: dict, k: int, records: dict, options: Options):
    """The rows of one notebook from the records of its re-check."""
    if p.problem:
        return _rows(p, p.problem, p.status), run
    claimed = notebooks.claimed_passes(nb, p.expected)
    own = notebooks.own_text(p.nb)
    rows = []
    for name in p.expected:
        f = found[name]
        if not f.checked:
            status, message = "missing", f"{name}: {f.problem}"
        elif f.source is None:
            status, message = "error", f"{name}: {f.problem}"
        else:
            record = records.get(f"{k}/{name}")
            status, message = answers.judge(name, record, options.case_timeout, name in claimed, own)
        rows.append(GradeRow(p.job.student, p.job.label, name, status, message))
    return rows, run


def _run_notebook(p: Plan, notebook: Path, work: Path, env: dict, options: Options, box: sandbox.Sandbox):
    """Run one notebook in a fresh kernel: (how it ended, the executed notebook or the submitted one)."""
    import nbformat

    spec = {
        "notebook": str(notebook),
        "executed": str(work / f"executed-{time.monotonic_ns()}.ipynb"),
        "report": str(work / f"report-{time.monotonic_ns()}.json"),
        "timeout": options.timeout,
        "memory_mb": options.memory_mb,
    }
    spec_path = work / f"notebook-{time.monotonic_ns()}.json"
    spec_path.write_text(json.dumps(spec))
    started = time.monotonic()
    child = box.run(sandbox.worker_argv("notebook", spec_path), work, env, options.timeout + 90, options.memory_mb)
    run = _read_report(Path(spec["report"]), p, notebooks.own_text(p.nb)) if not child.killed else None
    if run is None:
        run = NotebookRun(p.job.student, p.job.label, *_child_outcome(child, options), time.monotonic() - started)
    try:
        nb = nbformat.read(spec["executed"], as_version=4) if Path(spec["executed"]).is_file() else p.nb
    except Exception:  # an executed copy the kernel garbled: the notebook as handed in
        nb = p.nb
    return run, nb if isinstance(nb, dict) else p.nb


def _child_outcome(child: sandbox.ChildResult, options: Options) -> tuple[str, str]:
    """(outcome, detail) of a notebook run that left no report; the log's last line only by its kind."""
    if child.killed == "timeout":
        return "timeout", f"ran past its {options.timeout:g} s limit"
    if child.killed == "memory":
        return "died", f"its processes used more than {options.memory_mb} MB of memory together"
    last = (child.log.strip().splitlines() or [""])[-1]
    kind = re.match(r"[A-Za-z_][\w.]*(Error|Exception|Exit|Interrupt)\b", last)
    return "died", f"the run stopped (exit code {child.code})" + (f": {kind.group(0)}" if kind else "")


def _read_report(path: Path, p: Plan, own: str) -> NotebookRun | None:
    """The run's report, None if it is missing or garbled (the notebook's code could write it)."""
    try:
        report = json.loads(path.read_text())
        outcome, cell, seconds = report["outcome"], int(report["cell"]), float(report["seconds"])
        ename, evalue = str(report.get("ename", "")), str(report.get("evalue", ""))
    except (OSError, ValueError, TypeError, KeyError, AttributeError, OverflowError):
        return None
    if outcome not in OUTCOMES:
        return None
    ename = re.sub(r"\W", "", ename)[:60] or "an error"
    detail = {
        "ok": "",
        "error": f"cell {cell} raised {ename}" + (f": {answers.own(evalue, own, 300)}" if evalue.strip() else ""),
        "timeout": f"ran past its {float(report.get('timeout', 0)):g} s limit in cell {cell}",
        "died": f"the kernel died in cell {cell} (memory limit, a crash or an exit)"
        if report.get("dead")
        else f"could not run the notebook ({ename})",
    }[outcome]
    return NotebookRun(p.job.student, p.job.label, outcome, detail, seconds)


def collect_answers(items: list, folder: Path, work: Path, env: dict, options: Options, box: sandbox.Sandbox):
    """Records of every (key, solution), one check process at a time; a process that dies costs one exercise."""
    from ..exercises import EXERCISES

    results: dict[str, dict] = {}
    remaining = list(items)
    while remaining:
        out = work / f"answers-{time.monotonic_ns()}.jsonl"
        spec: dict[str, Any] = {
            "exercises": [{"key": key, "name": f.name, "source": f.source} for key, f in remaining],
            "answers": str(out),
            "folder": str(folder),
            "case_timeout": options.case_timeout,
            "memory_mb": options.memory_mb,
        }
        spec_path = work / f"answers-{time.monotonic_ns()}.json"
        spec_path.write_text(json.dumps(spec))
        cases = sum(len(EXERCISES[f.name].cases) + 1 for _, f in remaining)
        limit = 120 + cases * options.case_timeout
        child = box.run(sandbox.worker_argv("answers", spec_path), work, env, limit, options.memory_mb)
        keys = {key for key, _ in remaining}
        for line in out.read_text(errors="replace").splitlines() if out.is_file() else []:
            try:
                record = json.loads(line)
            except ValueError:
                continue
            if answers.valid_record(record) and record["key"] in keys:
                results.setdefault(record["key"], record)
            elif isinstance(record, dict) and record.get("key") in keys:  # forged or garbled: no answer
                results.setdefault(record["key"], {"error": "the check process wrote an answer that cannot be read"})
        left = [(key, f) for key, f in remaining if key not in results]
        if left:  # the process stopped during the first of these
            why = {"timeout": "timed out", "memory": f"used more than {options.memory_mb} MB"}.get(
                child.killed, f"stopped (exit code {child.code})"
            )
            results[left[0][0]] = {"error": f"the check process {why} while checking this exercise"}
            left = left[1:]
        remaining = left
    return results
