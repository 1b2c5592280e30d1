"""Grading students' notebooks: run each one, re-check every exercise in a clean process.

``mingle.grade("submissions", out="grades/grades.csv")`` (or ``python -m mingle grade
submissions --out grades/grades.csv``) grades a folder with one entry per student: a
subfolder of notebooks, or a single ``.ipynb`` file. For every notebook it

1. runs a copy (in a temporary folder) in a fresh Jupyter kernel in fast mode
   (``MINGLE_FAST=1 MINGLE_STATIC=1``), under a time limit for the whole notebook and an
   address-space limit (``RLIMIT_AS``), and records how the run ended: to the end, with an
   error in a cell, past its time limit, or with the kernel dead;
2. takes the exercises the chapter should hold from the kit's registry
   (``mingle.exercises.EXERCISES``, by the module ``chNN`` that registered them), not from
   the notebook, so a deleted check cell is an exercise "missing";
3. reads each exercise's function out of the notebook's cells (the last ``def NAME`` before
   the check cell, with the imports, functions, classes and literal constants defined
   before it) and runs it on the exercise's cases in a separate process; that process only
   records the answers, and this one compares them with the reference solution through the
   kit's own :func:`mingle.exercises.assess`. Nothing a notebook changes in
   ``mingle.exercises`` (its check, its registry, a reference solution) reaches that
   comparison, and the reference solutions are hidden from the function while it runs.

It writes ``grades.csv`` (one row per student, notebook and exercise: ``student, notebook,
exercise, status, message`` with status ``passed``, ``failed``, ``not implemented``,
``error`` or ``missing``), ``grades_summary.csv`` (per student: passed, total, score, how
each notebook ran) and ``feedback/<student>.md`` (every check's message: input, expected,
got, hint). Nothing under the submissions folder is written.

The limits guard against runaway loops and memory, not against a hostile student: a
notebook runs as the grading user. Grade inside the Docker image, with the submissions
mounted read-only and no network (see the instructors' page). As a last guard, grading
stops if the kit's grading code (``mingle/__init__.py``, this module, ``mingle/exercises/``)
changes while the notebooks run.

Example::

    grades = mingle.grade("submissions", out="grades/grades.csv", jobs=2, timeout=600)
    print(grades.scores)  # {"alice": (3, 3), "bob": (1, 3)}
"""

from __future__ import annotations

import ast
import copy
import csv
import dataclasses
import hashlib
import json
import os
import re
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

STATUSES = ("passed", "failed", "not implemented", "error", "missing")
_KIT = Path(__file__).resolve().parent
_KIT_ROOT = _KIT.parent
_MAX_NUMEL = 10_000  # a bigger answer is reported by its shape, never compared
_BOOT = "import sys; sys.path.insert(0, sys.argv[1]); from mingle.grading import _worker; _worker(sys.argv[2:])"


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
    """What :func:`grade` wrote: the rows of ``grades.csv``, each notebook's run, the paths."""

    rows: list[GradeRow]
    runs: list[NotebookRun]
    csv: Path
    summary_csv: Path
    feedback: Path
    scores: dict[str, tuple[int, int]] = field(default_factory=dict)


class KitModified(RuntimeError):
    """A submission changed the kit's own files while it was graded."""


# --------------------------------------------------------------------------- the registry


def chapter_exercises() -> dict[int, list[str]]:
    """The exercises of each chapter, from the kit's registry: ``{2: ["team_return", "returns_to_go"], ...}``."""
    from .exercises import CHAPTER_OF, EXERCISES

    chapters: dict[int, list[str]] = {}
    for name in EXERCISES:
        m = re.fullmatch(r"mingle\.exercises\.ch(\d+)", CHAPTER_OF[name])
        if m:
            chapters.setdefault(int(m.group(1)), []).append(name)
    return chapters


# --------------------------------------------------------------------------- reading notebooks


def _code_cells(nb: dict) -> list[tuple[int, str]]:
    """(index in the notebook, Python source) of every code cell, IPython syntax turned into Python."""
    from IPython.core.inputtransformer2 import TransformerManager

    transform = TransformerManager().transform_cell
    cells = []
    for index, cell in enumerate(nb.get("cells", [])):
        if cell.get("cell_type") != "code":
            continue
        source = cell.get("source", "")
        source = "".join(source) if isinstance(source, list) else str(source)
        try:
            source = transform(source)
        except Exception:  # left as it is: ast reports the problem
            pass
        cells.append((index, source))
    return cells


def _parse(source: str) -> ast.Module | None:
    try:
        return ast.parse(source)
    except (SyntaxError, ValueError):
        return None


def _checked_names(tree: ast.Module | None, source: str) -> set[str]:
    """Exercise names passed to a ``check("name", ...)`` call in a cell."""
    if tree is None:  # a cell that does not parse: fall back on the text
        return set(re.findall(r"\bcheck\(\s*[\"']([A-Za-z_]\w*)[\"']", source))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and node.args and isinstance(node.args[0], ast.Constant):
            func = node.func
            called = func.attr if isinstance(func, ast.Attribute) else getattr(func, "id", None)
            if called == "check" and isinstance(node.args[0].value, str):
                names.add(node.args[0].value)
    return names


def _literal(node: ast.AST) -> bool:
    try:
        ast.literal_eval(node)
        return True
    except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError):
        return False


def _definitions(tree: ast.Module) -> list[ast.stmt]:
    """A cell's imports, function and class definitions and literal constants (nothing that runs code)."""
    kept = []
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.module == "__future__":
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom, ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            kept.append(node)
        elif isinstance(node, ast.Assign) and _literal(node.value):
            kept.append(node)
        elif isinstance(node, ast.AnnAssign) and node.value is not None and _literal(node.value):
            kept.append(node)
    return kept


@dataclass(frozen=True)
class Solution:
    """What a notebook holds for one exercise: whether its check cell is there, and the source to re-check."""

    name: str
    checked: bool
    source: str | None  # the function with the definitions before it; None when there is none
    problem: str  # why there is no source ("" when there is one)


def find_solution(nb: dict, name: str) -> Solution:
    """The source the re-check runs for exercise ``name`` of notebook ``nb`` (an ``.ipynb`` dict).

    That is the last top-level ``def name`` in the code cells before the first cell that calls
    ``check("name", ...)``, together with every import, function, class and literal constant
    those cells define (nothing else of them runs).

    Example::

        nb = json.loads(Path("alice/02_torchrl_tensordict.ipynb").read_text())
        print(find_solution(nb, "team_return").source)
    """
    parsed = [(index, source, _parse(source)) for index, source in _code_cells(nb)]
    check_at = next((k for k, (_, src, tree) in enumerate(parsed) if name in _checked_names(tree, src)), None)
    if check_at is None:
        return Solution(
            name, False, None, f'its check cell, mingle.exercises.check("{name}", ...), is not in the notebook'
        )
    before = parsed[:check_at]
    defined = any(
        isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name == name
        for _, _, tree in before
        if tree is not None
        for node in tree.body
    )
    if not defined:
        broken = [(i, src) for i, src, tree in before if tree is None and re.search(rf"\bdef\s+{name}\b", src)]
        if broken:
            index, src = broken[-1]
            return Solution(
                name, True, None, f"the cell defining it (cell {index + 1}) does not parse: {_syntax_error(src)}"
            )
        return Solution(name, True, None, f"no `def {name}(...)` in the cells before its check cell")
    nodes = [node for _, _, tree in before if tree is not None for node in _definitions(tree)]
    return Solution(name, True, ast.unparse(ast.Module(body=nodes, type_ignores=[])), "")


def _syntax_error(source: str) -> str:
    try:
        ast.parse(source)
    except SyntaxError as err:
        return f"SyntaxError: {err.msg} (line {err.lineno})"
    return "SyntaxError"


def _expected(nb: dict, path: Path, chapter: int | None, known: dict[int, list[str]]) -> tuple[list[str], str]:
    """The exercises a notebook must hold, and why there are none if so.

    The chapter is ``chapter`` if given, else the number the file name starts with
    (``02_torchrl_tensordict.ipynb``), else the chapter(s) of the check cells it calls.
    """
    m = re.match(r"(\d+)[_\-. ]", path.name)
    if chapter is None and m:
        chapter = int(m.group(1))
        if chapter not in known:
            return [], f"chapter {chapter} (from the file name) has no exercises in the kit's registry"
    if chapter is not None:
        return list(known[chapter]), ""
    names: set[str] = set()
    for _, source in _code_cells(nb):
        names |= _checked_names(_parse(source), source)
    chapters = sorted(ch for ch, exercises in known.items() if names & set(exercises))
    if not chapters:
        return [], "cannot tell the chapter: name the file NN_<name>.ipynb or pass chapter="
    return [name for ch in chapters for name in known[ch]], ""


# --------------------------------------------------------------------------- answers (JSON, never pickle)


def _encode(value: Any, depth: int = 0) -> Any:
    import numpy as np
    import torch

    if isinstance(value, torch.Tensor):
        if value.numel() > _MAX_NUMEL or value.is_complex():
            return {"opaque": f"tensor{tuple(value.shape)} ({value.dtype})"}
        t = value.detach().cpu()
        return {"tensor": t.tolist(), "dtype": str(t.dtype).removeprefix("torch."), "shape": list(t.shape)}
    if isinstance(value, np.ndarray):
        return _encode(torch.as_tensor(value), depth) if value.dtype.kind in "biuf" else {"opaque": repr(value)[:500]}
    if isinstance(value, np.generic):
        value = value.item()
    if value is None or isinstance(value, (bool, int, float, str)):
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > 2**62:
            return {"opaque": repr(value)[:500]}
        return {"plain": value if not isinstance(value, str) else value[:2000]}
    if isinstance(value, (tuple, list)) and depth < 8 and len(value) <= 100:
        return {"tuple" if isinstance(value, tuple) else "list": [_encode(v, depth + 1) for v in value]}
    try:
        text = repr(value)[:500]
    except Exception:
        text = f"<{type(value).__name__}>"
    return {"opaque": text}


class _Opaque:
    """An answer that cannot be compared (an object the check never expects): shown as it was."""

    def __init__(self, text: str) -> None:
        self.text = text

    def __repr__(self) -> str:
        return self.text


def _decode(data: Any) -> Any:
    import torch

    if not isinstance(data, dict) or len(data) == 0:
        return _Opaque(repr(data)[:500])
    if "tensor" in data:
        dtype = getattr(torch, str(data.get("dtype")), None)
        if not isinstance(dtype, torch.dtype):
            return _Opaque(f"tensor of unknown dtype {data.get('dtype')!r}")
        try:
            return torch.tensor(data["tensor"], dtype=dtype).reshape(data["shape"])
        except Exception:
            return _Opaque("a tensor that could not be read back")
    if "plain" in data:
        return data["plain"]
    if "tuple" in data:
        return tuple(_decode(v) for v in data["tuple"])
    if "list" in data:
        return [_decode(v) for v in data["list"]]
    return _Opaque(str(data.get("opaque", "?"))[:500])


class _NoAnswer(BaseException):  # not an Exception: assess() must not report it as the student's error
    def __init__(self, why: str) -> None:
        super().__init__(why)
        self.why = why


class _Replay:
    """A stand-in for the student's function that gives back, case by case, what it answered."""

    def __init__(self, answers: list[dict], case_timeout: float) -> None:
        self.answers, self.case_timeout, self.calls = list(answers), case_timeout, 0

    def __call__(self, *args: Any) -> Any:
        self.calls += 1
        if self.calls > len(self.answers):
            raise _NoAnswer("has no answer: the check process stopped before it")
        answer = self.answers[self.calls - 1]
        if "value" in answer:
            return _decode(answer["value"])
        if answer.get("not_implemented"):
            raise NotImplementedError
        if answer.get("timeout"):
            raise _NoAnswer(f"did not return within {self.case_timeout:g} s")
        kind = re.sub(r"\W", "", str(answer.get("raised", "Exception")))[:60] or "Exception"
        raise type(kind, (Exception,), {})(str(answer.get("message", ""))[:1000])


def _judge(name: str, answers: dict | None, case_timeout: float, claimed_pass: bool) -> tuple[str, str]:
    """(status, message) of one exercise from the answers the check process recorded."""
    from . import exercises

    if answers is None:
        return "error", f"{name}: the check process stopped before reaching this exercise"
    if "error" in answers:
        return "error", f"{name}: {answers['error']}"
    replay = _Replay(answers.get("answers", []), case_timeout)
    try:
        result = exercises.assess(name, replay)
        status, message = result.status, result.message
    except _NoAnswer as stop:
        case = exercises.EXERCISES[name].cases[replay.calls - 1]
        status, message = "error", f"{name}: case {replay.calls} ({case.note}) {stop.why}"
    if status != "passed" and claimed_pass:
        message += (
            "\n  note:     the notebook's own check cell printed a pass; this re-check in a clean process did not"
        )
    return status, message


# --------------------------------------------------------------------------- the worker processes


def _limit_memory(memory_mb: int) -> None:
    import resource

    limit = memory_mb * 2**20
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))


def _worker(argv: list[str]) -> None:
    """Entry point of the child processes: ``notebook SPEC.json`` or ``answers SPEC.json``."""
    mode, spec_path = argv
    spec = json.loads(Path(spec_path).read_text())
    _limit_memory(int(spec["memory_mb"]))
    if mode == "notebook":
        _run_notebook(spec)
    elif mode == "answers":
        _record_answers(spec)
    else:
        raise SystemExit(f"unknown worker mode {mode!r}")


def _run_notebook(spec: dict) -> None:
    """Execute one notebook cell by cell in a fresh kernel; write the executed copy and how it ended."""
    import nbformat
    from nbclient import NotebookClient
    from nbclient.exceptions import CellTimeoutError, DeadKernelError

    src, started = Path(spec["notebook"]), time.monotonic()
    nb = nbformat.read(src, as_version=4)
    client = NotebookClient(
        nb,
        kernel_name="python3",
        allow_errors=True,
        shutdown_kernel="immediate",
        resources={"metadata": {"path": str(src.parent)}},
    )
    deadline = started + float(spec["timeout"])
    outcome, detail, index = "ok", "", -1
    try:
        with client.setup_kernel():
            for index, cell in enumerate(nb.cells):
                if cell.cell_type != "code":
                    continue
                left = deadline - time.monotonic()
                if left <= 0:
                    raise CellTimeoutError("the notebook's time is up")
                client.timeout = max(1, int(left))
                client.execute_cell(cell, index)
                error = next((o for o in cell.get("outputs", []) if o.get("output_type") == "error"), None)
                if error is not None and outcome == "ok":
                    outcome = "error"
                    evalue = str(error.get("evalue") or "")[:300]
                    detail = f"cell {index + 1} raised {error.get('ename')}" + (f": {evalue}" if evalue else "")
    except CellTimeoutError:
        outcome, detail = "timeout", f"ran past its {float(spec['timeout']):g} s limit in cell {index + 1}"
    except DeadKernelError:
        outcome, detail = "died", f"the kernel died in cell {index + 1} (memory limit, a crash or an exit)"
    except Exception as err:  # the kernel did not start, or the client failed
        outcome, detail = "died", f"could not run the notebook: {type(err).__name__}: {str(err)[:300]}"
    nbformat.write(nb, spec["executed"])
    report = {"outcome": outcome, "detail": detail, "seconds": time.monotonic() - started}
    Path(spec["report"]).write_text(json.dumps(report))


class _OutOfTime(BaseException):
    pass


def _record_answers(spec: dict) -> None:
    """Run each exercise's extracted source on the kit's cases and record the answers (JSON lines)."""
    import mingle  # noqa: F401  (what a notebook imports first: torch, the kit)
    from mingle import exercises

    wanted = [item["name"] for item in spec["exercises"]]
    cases = {name: [copy.deepcopy(case.args) for case in exercises.EXERCISES[name].cases] for name in wanted}
    _hide_reference_solutions(exercises)
    sys.path.append(spec["folder"])  # the student's own modules, after the kit and its dependencies
    os.chdir(spec["folder"])

    def out_of_time(signum: int, frame: Any) -> None:
        raise _OutOfTime

    signal.signal(signal.SIGALRM, out_of_time)
    with open(spec["answers"], "a") as out:
        for item in spec["exercises"]:
            name = item["name"]
            namespace: dict[str, Any] = {"__name__": "submission"}
            try:
                signal.setitimer(signal.ITIMER_REAL, max(60.0, float(spec["case_timeout"])))
                exec(compile(item["source"], f"<{name}: the notebook's cells>", "exec"), namespace)
                fn = namespace[name]
                signal.setitimer(signal.ITIMER_REAL, 0)
            except BaseException as err:
                signal.setitimer(signal.ITIMER_REAL, 0)
                why = "took too long" if isinstance(err, _OutOfTime) else f"{type(err).__name__}: {_text(err)}"
                record = {"name": name, "error": f"the cells before the check do not run on their own: {why}"}
                out.write(json.dumps(record) + "\n")
                out.flush()
                continue
            answers = []
            for args in cases[name]:
                answers.append(_answer(fn, copy.deepcopy(args), float(spec["case_timeout"])))
                if "value" not in answers[-1]:
                    break  # assess() stops at the first case that raises
            out.write(json.dumps({"name": name, "answers": answers}) + "\n")
            out.flush()


def _answer(fn: Callable, args: tuple, seconds: float) -> dict:
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        value = fn(*args)
        signal.setitimer(signal.ITIMER_REAL, 0)
    except NotImplementedError:
        signal.setitimer(signal.ITIMER_REAL, 0)
        return {"not_implemented": True}
    except _OutOfTime:
        return {"timeout": True}
    except BaseException as err:
        signal.setitimer(signal.ITIMER_REAL, 0)
        return {"raised": type(err).__name__, "message": _text(err)}
    try:
        return {"value": _encode(value)}
    except Exception:  # e.g. a sparse tensor: shown, never compared
        return {"value": {"opaque": f"<{type(value).__name__}>"}}


def _text(err: BaseException) -> str:
    try:
        return str(err)[:1000]
    except Exception:
        return "?"


def _hide_reference_solutions(exercises: Any) -> None:
    """Swap every reference solution for one that refuses, so a function cannot hand in the kit's own."""

    def refused(*args: Any, **kwargs: Any) -> Any:
        raise RuntimeError("the kit's reference solutions are not available while grading")

    for name, ex in list(exercises.EXERCISES.items()):
        module = sys.modules.get(ex.solution.__module__)
        if module is not None and getattr(module, ex.solution.__name__, None) is ex.solution:
            setattr(module, ex.solution.__name__, refused)
        exercises.EXERCISES[name] = dataclasses.replace(ex, solution=refused)


# --------------------------------------------------------------------------- the grader


@dataclass(frozen=True)
class _Job:
    student: str
    notebook: Path  # inside the submissions
    folder: Path  # what is copied with it: the student's folder, or the notebook alone
    label: str  # the notebook's path within the student's folder


def _find_jobs(submissions: Path) -> list[_Job]:
    def notebooks_in(folder: Path) -> list[Path]:
        return sorted(
            p
            for p in folder.rglob("*.ipynb")
            if not any(part.startswith(".") or part == "__pycache__" for part in p.relative_to(folder).parts)
        )

    if submissions.is_file():
        if submissions.suffix != ".ipynb":
            raise ValueError(f"submissions must be a .ipynb file or a folder, got {submissions}")
        return [_Job(submissions.stem, submissions, submissions, submissions.name)]
    jobs: list[_Job] = []
    seen: dict[str, Path] = {}
    for entry in sorted(submissions.iterdir()):
        if entry.name.startswith(".") or entry.name == "__pycache__":
            continue
        if entry.is_dir():
            student, found = (
                entry.name,
                [_Job(entry.name, p, entry, p.relative_to(entry).as_posix()) for p in notebooks_in(entry)],
            )
        elif entry.suffix == ".ipynb":
            student, found = entry.stem, [_Job(entry.stem, entry, entry, entry.name)]
        else:
            continue
        if student in seen:
            raise ValueError(f"two submissions for student {student!r}: {seen[student]} and {entry}")
        seen[student] = entry
        jobs.extend(found)
    if not jobs:
        raise ValueError(f"no notebooks (*.ipynb) in {submissions}: one subfolder or .ipynb file per student")
    return jobs


def _fingerprint() -> dict[str, str]:
    """Hashes of the code a check process runs to record answers: the package's entry, this module, the exercises."""
    files = [_KIT / "__init__.py", _KIT / "grading.py", *sorted((_KIT / "exercises").glob("*.py"))]
    return {p.relative_to(_KIT).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest() for p in files if p.is_file()}


def _writable(folder: Path) -> None:
    for root, dirs, files in os.walk(folder):
        for name in [*dirs, *files]:
            p = Path(root) / name
            if not p.is_symlink():
                p.chmod(p.stat().st_mode | stat.S_IWUSR)


def _child_env(home: Path, threads: int) -> dict[str, str]:
    """The environment of a notebook's kernel and of a check process: fast mode and nothing of the grader's."""
    for sub in ("home", "tmp", "runtime", "ipython", "mpl"):
        (home / sub).mkdir(parents=True, exist_ok=True)
    return {
        "PATH": os.environ.get("PATH", "/usr/bin:/bin"),
        "LANG": "C.UTF-8",
        "HOME": str(home / "home"),
        "TMPDIR": str(home / "tmp"),
        "JUPYTER_RUNTIME_DIR": str(home / "runtime"),
        "IPYTHONDIR": str(home / "ipython"),
        "MPLCONFIGDIR": str(home / "mpl"),
        "MPLBACKEND": "Agg",
        "PYTHONPATH": str(_KIT_ROOT),
        "PYTHONDONTWRITEBYTECODE": "1",
        "MINGLE_FAST": "1",
        "MINGLE_STATIC": "1",
        "MINGLE_STRICT_CHECKS": "0",
        "OMP_NUM_THREADS": str(threads),
        "MKL_NUM_THREADS": str(threads),
        "WANDB_MODE": "disabled",
    }


def _run_child(mode: str, spec: dict, work: Path, env: dict[str, str], limit: float) -> tuple[int | None, str]:
    """Run a worker in its own session; kill the whole session past ``limit`` seconds. (exit code, stderr tail)."""
    spec_path = work / f"{mode}-{time.monotonic_ns()}.json"
    spec_path.write_text(json.dumps(spec))
    log = work / f"{spec_path.stem}.log"
    with open(log, "wb") as err:
        proc = subprocess.Popen(
            [sys.executable, "-I", "-c", _BOOT, str(_KIT_ROOT), mode, str(spec_path)],
            cwd=work,
            env=env,
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=err,
            start_new_session=True,
        )
        try:
            code: int | None = proc.wait(timeout=limit)
        except subprocess.TimeoutExpired:
            code = None
        finally:
            try:
                os.killpg(proc.pid, signal.SIGKILL)  # the kernel and anything the notebook started
            except (ProcessLookupError, PermissionError):
                pass
            proc.wait()
    return code, log.read_text(errors="replace")[-400:]


def _grade_one(job: _Job, expected: list[str], problem: str, tmp: Path, options: dict) -> tuple[list, NotebookRun]:
    """Run one notebook, then re-check each of its exercises; (rows, run)."""
    import nbformat

    work = Path(tempfile.mkdtemp(dir=tmp, prefix="job-"))
    env = _child_env(work / "env", options["threads"])
    folder = work / "submission"
    if job.folder.is_dir():
        shutil.copytree(job.folder, folder, symlinks=True, ignore=shutil.ignore_patterns(".git", "__pycache__"))
    else:
        folder.mkdir()
        shutil.copy2(job.notebook, folder / job.notebook.name)
    _writable(folder)
    notebook = folder / job.label
    spec = {
        "notebook": str(notebook),
        "executed": str(work / "executed.ipynb"),
        "report": str(work / "report.json"),
        "timeout": options["timeout"],
        "memory_mb": options["memory_mb"],
    }
    started = time.monotonic()
    code, log = _run_child("notebook", spec, work, env, options["timeout"] + 90)
    report_path = Path(spec["report"])
    if report_path.is_file():
        report = json.loads(report_path.read_text())
        run = NotebookRun(job.student, job.label, report["outcome"], report["detail"], report["seconds"])
    elif code is None:
        limit = options["timeout"]
        run = NotebookRun(
            job.student, job.label, "timeout", f"ran past its {limit:g} s limit", time.monotonic() - started
        )
    else:
        tail = log.strip().splitlines()[-1:] or [""]
        run = NotebookRun(job.student, job.label, "died", f"the run stopped (exit code {code}): {tail[0][:300]}", 0.0)
    if problem:
        return [GradeRow(job.student, job.label, "?", "error", problem)], run
    executed = Path(spec["executed"])
    try:
        nb = nbformat.read(executed if executed.is_file() else job.notebook, as_version=4)
    except Exception as err:
        return [GradeRow(job.student, job.label, n, "error", f"unreadable notebook: {err}") for n in expected], run
    found = {name: find_solution(nb, name) for name in expected}
    claimed = _claimed_passes(nb, expected)
    answers = _collect_answers([f for f in found.values() if f.source is not None], folder, work, env, options)
    rows = []
    for name in expected:
        f = found[name]
        if not f.checked:
            status, message = "missing", f"{name}: {f.problem}"
        elif f.source is None:
            status, message = "error", f"{name}: {f.problem}"
        else:
            status, message = _judge(name, answers.get(name), options["case_timeout"], name in claimed)
        rows.append(GradeRow(job.student, job.label, name, status, message))
    return rows, run


def _claimed_passes(nb: dict, names: Sequence[str]) -> set[str]:
    """Exercises whose check cell printed "all ... cases passed" when the notebook ran."""
    text = []
    for cell in nb.get("cells", []):
        for out in cell.get("outputs", []) if cell.get("cell_type") == "code" else []:
            if out.get("output_type") == "stream":
                t = out.get("text", "")
                text.append("".join(t) if isinstance(t, list) else str(t))
    printed = "\n".join(text)
    return {n for n in names if re.search(rf"^{re.escape(n)}: all \d+ cases passed", printed, re.MULTILINE)}


def _collect_answers(found: list[Solution], folder: Path, work: Path, env: dict, options: dict) -> dict[str, dict]:
    """Answers of every exercise, one check process at a time; a process that dies costs one exercise."""
    from .exercises import EXERCISES

    results: dict[str, dict] = {}
    remaining = list(found)
    while remaining:
        answers = work / f"answers-{time.monotonic_ns()}.jsonl"
        spec = {
            "exercises": [{"name": f.name, "source": f.source} for f in remaining],
            "answers": str(answers),
            "folder": str(folder),
            "case_timeout": options["case_timeout"],
            "memory_mb": options["memory_mb"],
        }
        cases = sum(len(EXERCISES[f.name].cases) + 1 for f in remaining)
        code, log = _run_child("answers", spec, work, env, 120 + cases * options["case_timeout"])
        for line in answers.read_text().splitlines() if answers.is_file() else []:
            try:
                record = json.loads(line)
            except json.JSONDecodeError:
                continue
            if isinstance(record, dict) and record.get("name") in {f.name for f in remaining}:
                results.setdefault(record["name"], record)
        left = [f for f in remaining if f.name not in results]
        if left:  # the process stopped during the first of these
            why = "timed out" if code is None else f"stopped (exit code {code})"
            tail = log.strip().splitlines()[-1:] or [""]
            results[left[0].name] = {"error": f"the check process {why} while checking this exercise {tail[0][:200]}"}
            left = left[1:]
        remaining = left
    return results


def _positive(name: str, value: float, minimum: float, unit: str = "") -> None:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or value < minimum:
        raise ValueError(f"{name} must be a number >= {minimum:g}{unit}, got {value!r}")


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
) -> Grades:
    """Grade every student's notebooks in ``submissions``; write ``out``, its summary and feedback files.

    Args:
        submissions: a folder with one subfolder (its ``.ipynb`` files) or ``.ipynb`` file per
            student, or a single notebook. Never written to: everything runs on copies.
        out: the grades CSV; ``<stem>_summary.csv`` is written beside it.
        jobs: notebooks graded at the same time, each in its own processes.
        timeout: seconds for one notebook's whole run (fast mode).
        memory_mb: address-space limit of each notebook's kernel and each check process.
        case_timeout: seconds for one call of a student's function in the re-check.
        chapter: the chapter every notebook belongs to; by default a notebook's file name
            (``NN_...ipynb``) or its check cells tell.
        feedback: folder for ``<student>.md`` (default: ``feedback/`` beside ``out``).
        progress: called with each notebook's run as it finishes.

    Example::

        grades = mingle.grade("submissions", out="grades/grades.csv", jobs=2)
        grades.scores["alice"]  # (passed, total)
    """
    submissions, out, feedback, known = _check_grade_args(
        submissions, out, feedback, jobs, timeout, memory_mb, case_timeout, chapter
    )
    summary_csv = out.with_name(f"{out.stem}_summary.csv")
    options = {
        "timeout": float(timeout),
        "memory_mb": int(memory_mb),
        "case_timeout": float(case_timeout),
        "threads": max(1, (os.cpu_count() or 1) // jobs),
    }
    plans = []
    for job in _find_jobs(submissions):
        try:
            nb = json.loads(job.notebook.read_text())
        except (OSError, ValueError) as err:
            plans.append((job, [], f"unreadable notebook: {type(err).__name__}: {err}"))
            continue
        plans.append((job, *_expected(nb, job.notebook, chapter, known)))
    results = _run_plans(plans, jobs, options, progress)
    rows = [row for k in sorted(results) for row in results[k][0]]
    runs = [results[k][1] for k in sorted(results)]
    grades = Grades(rows, runs, out, summary_csv, feedback)
    for student in dict.fromkeys(r.student for r in rows):
        mine = [r for r in rows if r.student == student and r.exercise != "?"]
        grades.scores[student] = (sum(r.status == "passed" for r in mine), len(mine))
    _write(grades)
    return grades


def _run_text(run: NotebookRun) -> str:
    if run.outcome == "ok":
        return f"ran to the end in {run.seconds:.0f} s"
    return {"error": "ran to the end; ", "timeout": "stopped: ", "died": "stopped: "}.get(run.outcome, "") + run.detail


def _write(grades: Grades) -> None:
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
            runs = "; ".join(f"{run.notebook}: {_run_text(run)}" for run in grades.runs if run.student == student)
            writer.writerow([student, passed, total, f"{passed}/{total}", runs])
    grades.feedback.mkdir(parents=True, exist_ok=True)
    for student, (passed, total) in grades.scores.items():
        lines = [f"# Feedback for {student}", "", f"Exercises passed: **{passed}/{total}**", ""]
        for run in (r for r in grades.runs if r.student == student):
            lines += [f"## {run.notebook}", "", f"The notebook {_run_text(run)}.", ""]
            for r in (r for r in grades.rows if r.student == student and r.notebook == run.notebook):
                lines += [f"### {r.exercise}: {r.status}", "", "```text", r.message, "```", ""]
        safe = re.sub(r"[^A-Za-z0-9._-]", "_", student) or "student"
        (grades.feedback / f"{safe}.md").write_text("\n".join(lines))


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
    return submissions, out, feedback, known


def _run_plans(plans, jobs: int, options: dict, progress) -> dict:
    """Grade every planned notebook, ``jobs`` at a time; stop if the kit's files change meanwhile."""
    before = _fingerprint()
    results: dict[int, tuple[list[GradeRow], NotebookRun]] = {}
    with tempfile.TemporaryDirectory(prefix="mingle-grade-") as tmp, ThreadPoolExecutor(jobs) as pool:
        futures = {
            pool.submit(_grade_one, job, expected, problem, Path(tmp), options): k
            for k, (job, expected, problem) in enumerate(plans)
        }
        for future in futures:
            k = futures[future]
            results[k] = future.result()
            now = _fingerprint()
            changed = sorted(f for f, h in now.items() if before.get(f) != h) + sorted(set(before) - set(now))
            if changed:
                for other in futures:
                    other.cancel()
                raise KitModified(
                    f"the kit's files changed while grading ({', '.join(changed[:5])}), after {plans[k][0].notebook}"
                    " or a notebook running beside it: grade inside the read-only Docker image"
                )
            if progress is not None:
                progress(results[k][1])
    return results
