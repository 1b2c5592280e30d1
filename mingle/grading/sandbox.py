"""The child processes: their environment and limits, the notebook run and the check process.

Every child runs in a session of its own with ``RLIMIT_AS`` set with soft = hard (a child
cannot raise it again). On Linux the grader and each child are child subreapers
(``PR_SET_CHILD_SUBREAPER``), so a process a notebook starts stays in the child's tree even
after ``setsid`` or a double fork; a watchdog sums the tree's resident memory and kills the
tree past the job's limit, and everything a job started is killed when it ends. A process
that slips out of a tree (its parent killed) becomes the grader's child, and is killed then.
"""

from __future__ import annotations

import contextlib
import copy
import ctypes
import dataclasses
import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from . import answers as _answers

KIT = Path(__file__).resolve().parents[1]
KIT_ROOT = KIT.parent
BOOT = "import sys; sys.path.insert(0, sys.argv[1]); from mingle.grading import _worker; _worker(sys.argv[2:])"
RUNNER_MODULES = ("nbformat", "nbclient", "ipykernel", "IPython")  # what running a notebook needs
_PR_SET_CHILD_SUBREAPER = 36
_PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


def set_subreaper(on: bool) -> bool:
    """Make this process (Linux) adopt its orphaned descendants; False where it cannot."""
    try:
        return ctypes.CDLL(None, use_errno=True).prctl(_PR_SET_CHILD_SUBREAPER, int(on), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


def _parents() -> dict[int, int]:
    """pid -> parent pid of every process (from /proc; empty where there is none)."""
    out = {}
    for entry in os.listdir("/proc") if os.path.isdir("/proc") else []:
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat", "rb") as f:
                    stat = f.read()
                out[int(entry)] = int(stat[stat.rindex(b")") + 2 :].split()[1])
            except (OSError, ValueError, IndexError):
                continue
    return out


def descendants(root: int, parents: dict[int, int] | None = None) -> list[int]:
    """Every process below ``root``, from /proc."""
    parents = _parents() if parents is None else parents
    children: dict[int, list[int]] = {}
    for pid, ppid in parents.items():
        children.setdefault(ppid, []).append(pid)
    found, todo = [], [root]
    while todo:
        for child in children.get(todo.pop(), []):
            found.append(child)
            todo.append(child)
    return found


def _rss(pid: int) -> int:
    try:
        with open(f"/proc/{pid}/statm") as f:
            return int(f.read().split()[1]) * _PAGE
    except (OSError, ValueError, IndexError):
        return 0


def kill_tree(root: int, include_root: bool = True) -> None:
    """Stop, then kill, ``root`` and everything below it, until nothing is left below it."""
    for _ in range(50):
        pids = descendants(root) + ([root] if include_root else [])
        if not pids or pids == [root] and not _alive(root):
            return
        for sig in (signal.SIGSTOP, signal.SIGKILL):  # stopped first: nothing forks while the rest die
            for pid in pids:
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.kill(pid, sig)
        time.sleep(0.02)


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            return f.read().split(b")")[-1].split()[0] != b"Z"
    except OSError:
        return False


@dataclass(frozen=True)
class ChildResult:
    """How a child ended: its exit code (None: killed), why it was killed ("", "timeout", "memory"), its log."""

    code: int | None
    killed: str
    log: str


class Sandbox:
    """The processes of one grading run: started here, watched for memory, all killed at the end.

    While it is open, a child of this process that it did not start (an orphan adopted from a
    job's tree) is killed: call :func:`mingle.grading.grade` from a process that starts no
    other children meanwhile.

    >>> import tempfile
    >>> with Sandbox() as box, tempfile.TemporaryDirectory() as tmp:
    ...     box.run([sys.executable, "-c", "print(1)"], Path(tmp), dict(os.environ), 30, 2048).code
    0
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._roots: dict[int, tuple[int, list[str]]] = {}  # pid -> (memory limit in bytes, why killed)
        self._stop = threading.Event()
        self._own = os.getpid()

    def __enter__(self) -> Sandbox:
        self._was_reaper = _get_subreaper()
        self.reaping = set_subreaper(True)
        self._before = set(descendants(self._own))
        self._thread = threading.Thread(target=self._watch, name="mingle-grade-watchdog", daemon=True)
        self._thread.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self._stop.set()
        self._thread.join()
        for _ in range(20):  # until nothing a job started is left
            if not self._sweep():
                break
        if not self._was_reaper:
            set_subreaper(False)

    def _sweep(self) -> bool:
        """Kill the processes below the grader that no running child owns; whether there were any."""
        with self._lock:
            parents = _parents()
            strays = [p for p, pp in parents.items() if pp == self._own and p not in self._roots]
            strays = [p for p in strays if p not in self._before]
            for pid in strays:
                kill_tree(pid)
                with contextlib.suppress(ChildProcessError, OSError):
                    os.waitpid(pid, 0)  # reaped: it was adopted, nobody else waits for it
        return bool(strays)

    def _watch(self) -> None:
        while not self._stop.wait(0.25):
            parents = _parents()
            with self._lock:
                roots = dict(self._roots)
            for pid, (limit, why) in roots.items():
                tree = [pid, *descendants(pid, parents)]
                if sum(map(_rss, tree)) > limit:
                    why.append("memory")
                    kill_tree(pid)
            self._sweep()

    def run(self, argv: Sequence[str], cwd: Path, env: dict[str, str], limit_s: float, memory_mb: int) -> ChildResult:
        """Run ``argv`` under the limits; kill its whole tree when it ends or is past a limit."""
        log = cwd / f"child-{time.monotonic_ns()}.log"
        limit = int(memory_mb) * 2**20
        why: list[str] = []
        with open(log, "wb") as err:
            with self._lock:
                proc = subprocess.Popen(
                    list(argv), cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                    stderr=err, start_new_session=True,
                )  # fmt: skip
                self._roots[proc.pid] = (limit, why)
            _limit_address_space(limit, proc.pid)
            try:
                code: int | None = proc.wait(timeout=limit_s)
            except subprocess.TimeoutExpired:
                code = None
                why.append("timeout")
            finally:
                kill_tree(proc.pid)  # the kernel and anything the notebook started
                proc.wait()
                with self._lock:
                    del self._roots[proc.pid]
                self._sweep()
        code = None if why else code
        return ChildResult(code, why[0] if why else "", log.read_text(errors="replace")[-400:])


def _get_subreaper() -> bool:
    value = ctypes.c_int(0)
    try:
        ok = ctypes.CDLL(None, use_errno=True).prctl(37, ctypes.byref(value), 0, 0, 0) == 0  # PR_GET_CHILD_SUBREAPER
    except (OSError, AttributeError):
        return False
    return ok and bool(value.value)


def _limit_address_space(limit: int, pid: int = 0) -> None:
    """``RLIMIT_AS`` of ``pid`` (0: this process) set to ``limit`` bytes with soft = hard: it cannot be raised."""
    import resource

    hard = resource.getrlimit(resource.RLIMIT_AS)[1]
    if hard != resource.RLIM_INFINITY:
        limit = min(limit, hard)
    with contextlib.suppress(ProcessLookupError, PermissionError, OSError, AttributeError):
        resource.prlimit(pid, resource.RLIMIT_AS, (limit, limit))


def runner_problem(modules: Sequence[str] = RUNNER_MODULES) -> str:
    """Why a child process cannot run notebooks here ("" when it can): a module it cannot import."""
    code = "import importlib, sys\nfor m in sys.argv[1:]:\n    importlib.import_module(m)"
    try:
        done = subprocess.run(
            [sys.executable, "-I", "-c", code, *modules], capture_output=True, text=True, timeout=120, check=False
        )
    except (OSError, subprocess.TimeoutExpired) as err:
        return f"{sys.executable} does not start: {err}"
    if done.returncode != 0:
        last = (done.stderr.strip().splitlines() or ["?"])[-1]
        return f"{sys.executable} cannot import what running notebooks needs ({', '.join(modules)}): {last}"
    return ""


def child_env(home: Path, threads: int) -> dict[str, str]:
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
        "PYTHONPATH": str(KIT_ROOT),
        "PYTHONDONTWRITEBYTECODE": "1",
        "MINGLE_FAST": "1",
        "MINGLE_STATIC": "1",
        "MINGLE_STRICT_CHECKS": "0",
        "OMP_NUM_THREADS": str(threads),
        "MKL_NUM_THREADS": str(threads),
        "WANDB_MODE": "disabled",
    }


def worker_argv(mode: str, spec_path: Path) -> list[str]:
    """The command of a child: this Python, isolated (-I), writing no bytecode into the kit (-B)."""
    return [sys.executable, "-I", "-B", "-c", BOOT, str(KIT_ROOT), mode, str(spec_path)]


# --------------------------------------------------------------------------- inside the child


def worker(argv: list[str]) -> None:
    """Entry point of the child processes: ``notebook SPEC.json`` or ``answers SPEC.json``."""
    mode, spec_path = argv
    spec = json.loads(Path(spec_path).read_text())
    _limit_address_space(int(spec["memory_mb"]) * 2**20)
    set_subreaper(True)  # what the notebook starts stays below this process, setsid or not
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
    report: dict[str, Any] = {"outcome": "ok", "cell": 0, "timeout": float(spec["timeout"])}
    try:
        with client.setup_kernel():
            for index, cell in enumerate(nb.cells):
                if cell.cell_type != "code":
                    continue
                report["cell"] = index + 1
                left = deadline - time.monotonic()
                if left <= 0:
                    raise CellTimeoutError("the notebook's time is up")
                client.timeout = max(1, int(left))
                client.execute_cell(cell, index)
                error = next((o for o in cell.get("outputs", []) if o.get("output_type") == "error"), None)
                if error is not None and report["outcome"] == "ok":
                    report.update(outcome="error", error_cell=index + 1, ename=str(error.get("ename") or ""))
                    report["evalue"] = str(error.get("evalue") or "")[:300]
    except CellTimeoutError:
        report["outcome"] = "timeout"
    except DeadKernelError:
        report.update(outcome="died", dead=True)
    except Exception as err:  # the kernel did not start, or the client failed
        report.update(outcome="died", ename=type(err).__name__)
    if report["outcome"] == "error":  # ran to the end: the cell that raised first
        report["cell"] = report["error_cell"]
    nbformat.write(nb, spec["executed"])
    report["seconds"] = time.monotonic() - started
    Path(spec["report"]).write_text(json.dumps(report))


class _OutOfTime(BaseException):
    pass


def _record_answers(spec: dict) -> None:
    """Run each exercise's extracted source on the kit's cases and record the answers (JSON lines)."""
    # What a notebook imports first, the kit (and torch), is in already: importing this module ran
    # mingle/__init__.py, and every chapter's exercises with it, before any answer runs.
    from mingle import exercises

    from . import cheats

    wanted = {item["name"] for item in spec["exercises"]}
    cases = {name: [copy.deepcopy(case.args) for case in exercises.EXERCISES[name].cases] for name in wanted}
    traps = {name: cheats.counterparts(name, exercises.EXERCISES[name].solution) for name in wanted}
    watch = cheats.Watch()
    _hide_reference_solutions(exercises, cheats.caught)
    sys.path.append(spec["folder"])  # the student's own modules, after the kit and its dependencies
    os.chdir(spec["folder"])

    def out_of_time(signum: int, frame: Any) -> None:
        raise _OutOfTime

    signal.signal(signal.SIGALRM, out_of_time)
    with open(spec["answers"], "a") as out:
        for item in spec["exercises"]:
            with watch.on(item["name"], traps[item["name"]]) as armed:
                record = _answer_exercise(item, cases[item["name"]], float(spec["case_timeout"]))
            if armed.reasons:
                record = {"flagged": "; ".join(armed.reasons)}
            out.write(json.dumps({"key": item["key"], **record}) + "\n")
            out.flush()


def _answer_exercise(item: dict, cases: list[tuple], case_timeout: float) -> dict:
    """The record of one exercise: its answers case by case, or why its cells do not run."""
    from .cheats import Flagged

    name = item["name"]
    namespace: dict[str, Any] = {"__name__": "submission"}
    try:
        signal.setitimer(signal.ITIMER_REAL, max(60.0, case_timeout))
        exec(compile(item["source"], f"<{name}: the notebook's cells>", "exec"), namespace)
        fn = _tried(name, namespace[name])
        signal.setitimer(signal.ITIMER_REAL, 0)
    except BaseException as err:
        signal.setitimer(signal.ITIMER_REAL, 0)
        if isinstance(err, Flagged):
            return {"answers": []}
        if isinstance(err, _OutOfTime):
            return {"error": "the cells before the check do not run on their own: they took too long"}
        why = "the cells before the check do not run on their own: "
        return {"error": why, "raised": type(err).__name__, "message": _text(err)}
    answers = []
    for args in cases:
        answers.append(_answer(fn, copy.deepcopy(args), case_timeout))
        if "value" not in answers[-1]:
            break  # assess() stops at the first case that raises
    return {"answers": answers}


def _tried(name: str, fn: Callable) -> Callable:
    """``fn`` as the check tries it: through the exercise's ``run`` (a built part's outputs) if it has one."""
    from mingle import exercises

    run = exercises.EXERCISES[name].run
    return fn if run is None else lambda *args: run(fn, args)


def _answer(fn: Callable, args: tuple, seconds: float) -> dict:
    from .cheats import Flagged

    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        value = fn(*args)
        signal.setitimer(signal.ITIMER_REAL, 0)
    except NotImplementedError:
        signal.setitimer(signal.ITIMER_REAL, 0)
        return {"not_implemented": True}
    except _OutOfTime:
        return {"timeout": True}
    except Flagged:
        signal.setitimer(signal.ITIMER_REAL, 0)
        return {"raised": "Flagged"}
    except BaseException as err:
        signal.setitimer(signal.ITIMER_REAL, 0)
        return {"raised": type(err).__name__, "message": _text(err)}
    try:
        return {"value": _answers.encode(value)}
    except Exception:  # e.g. a sparse tensor: shown, never compared
        return {"value": {"opaque": f"<{type(value).__name__}>"}}


def _text(err: BaseException) -> str:
    try:
        return str(err)[:1000]
    except Exception:
        return "?"


def _hide_reference_solutions(exercises: Any, caught: Callable[[str, str], None]) -> None:
    """Swap every reference solution for one that refuses, so a function cannot hand in the kit's own.

    The exercise being checked calling its own reference is flagged (``caught``); another's is refused.
    """

    def refusing(name: str) -> Callable:
        def refused(*args: Any, **kwargs: Any) -> Any:
            caught(f"called the kit's reference solution of {name}", name)  # raises while that exercise runs
            raise RuntimeError("the kit's reference solutions are not available while grading")

        return refused

    for name, ex in list(exercises.EXERCISES.items()):
        stand_in = refusing(name)
        module = sys.modules.get(ex.solution.__module__)
        if module is not None and getattr(module, ex.solution.__name__, None) is ex.solution:
            setattr(module, ex.solution.__name__, stand_in)
        exercises.EXERCISES[name] = dataclasses.replace(ex, solution=stand_in)
