"""Results files: where the kit's measured results live, the one provenance header every file
opens with, writing them, and reading numbers back out of them for prose (:func:`quote`).

Every script in ``benchmarks/`` writes ``mingle/results/<name>.json`` through
:func:`write_results`, its header from :func:`provenance` (the command that reproduces the
file, the commit, the machine and the torch threads) or, for a comparison of training recipes,
:func:`results_header`; the book and the README read them with :func:`benchmark_results`.
"""

from __future__ import annotations

import json
import os
import platform
import shlex
import subprocess
import sys
from importlib import resources
from pathlib import Path

import torch

from ..files import write_text
from ..training.evaluation import json_safe
from .stats import CONFIDENCE

ROOT = Path(__file__).resolve().parents[2]  # the repository (git_commit asks git about it)


def results_folder() -> Path:
    """Where the kit's measured results live (``mingle/results``, shipped with the package)."""
    return Path(str(resources.files("mingle").joinpath("results")))


def git_commit() -> str:
    """``git rev-parse HEAD`` of the kit, with ``-dirty`` when tracked files other than the
    committed run folders (``benchmarks/checkpoints``, which a training in progress rewrites)
    differ from it."""
    status = ["git", "status", "--porcelain", "-uno", "--", ".", ":!benchmarks/checkpoints"]
    try:
        head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=ROOT, capture_output=True, text=True, check=True)
        dirty = subprocess.run(status, cwd=ROOT, capture_output=True, text=True)
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return head.stdout.strip() + ("-dirty" if dirty.stdout.strip() else "")


def machine() -> str:
    """The CPU model, its logical cores, the OS and the Python and torch versions."""
    model = platform.processor() or platform.machine()
    try:
        lines = Path("/proc/cpuinfo").read_text().splitlines()
        model = next(line.split(":", 1)[1].strip() for line in lines if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return (
        f"{model}, {os.cpu_count()} logical cores, {platform.system()} {platform.machine()}, "
        f"Python {platform.python_version()}, torch {torch.__version__}"
    )


def provenance(command: str) -> dict:
    """The header every results file opens with: the command that reproduces it, the commit,
    the machine and the torch threads it ran with."""
    return {"command": command, "commit": git_commit(), "machine": machine(), "threads": torch.get_num_threads()}


def results_header(command: str, frames_per_run: int, episodes: int, eval_seed: int, **more) -> dict:
    """:func:`provenance` for a comparison of training recipes: with the frames per run, the
    judging episodes and their first seed, the confidence of its intervals, then ``more`` (e.g.
    ``conditions``), and an empty ``"arms"`` for the caller to fill."""
    head = provenance(command)
    return {
        "command": head["command"],
        "commit": head["commit"],
        "frames_per_run": frames_per_run,
        "machine": head["machine"],
        "threads": head["threads"],
        "episodes": episodes,
        "eval_seed": eval_seed,
        "confidence": CONFIDENCE,
        **more,
        "arms": {},
    }


def write_results(path: str | Path, results: dict, indent: int = 1) -> Path:
    """Write ``results`` as JSON to ``path`` atomically, nan and infinities as ``null``; a bare
    name (no folder, not ending in ``.json``; it may hold dots, as ``filter_cut_0.25`` does) is
    a file of :func:`results_folder`."""
    path = Path(path)
    if path.parent == Path(".") and path.suffix != ".json":
        path = results_folder() / f"{path}.json"
    return write_text(path, json.dumps(json_safe(results), indent=indent) + "\n")


def command_line(script: str, argv: list[str] | None = None, drop: tuple[str, ...] = ()) -> str:
    """The shell command that reran ``script`` with ``argv`` (default ``sys.argv[1:]``), quoted so it
    can be pasted back, without the options in ``drop`` (``--name value`` pairs that describe a run
    rather than reproduce it).

    >>> command_line("benchmarks/teams.py", ["card", "x", "--conditions", "two runs at once"], ("--conditions",))
    'python benchmarks/teams.py card x'
    >>> command_line("benchmarks/teams.py", ["candidate", "x", "--conditions", "two runs at once"])
    "python benchmarks/teams.py candidate x --conditions 'two runs at once'"
    """
    args = list(sys.argv[1:] if argv is None else argv)
    kept = []
    while args:
        arg = args.pop(0)
        name = arg.split("=", 1)[0]
        if name in drop:
            if "=" not in arg and args:
                args.pop(0)
            continue
        kept.append(arg)
    return shlex.join(["python", script, *kept])


def benchmark_results(name: str) -> dict:
    """Measured results shipped with the kit (``mingle/results/<name>.json``), written by
    the scripts in ``benchmarks/``: e.g. ``"shaping_corridor"``, ``"curriculum_doors"``."""
    folder = results_folder()
    path = folder / f"{name}.json"
    if not path.is_file():
        names = sorted(p.stem for p in folder.glob("*.json"))
        raise ValueError(f"no results called {name!r}; shipped: {names}")
    return json.loads(path.read_text())


def _walk(value: object, steps: list[str], spec: str, where: str) -> object:
    """Follow ``steps`` into nested lists (by index) and dicts. A key may hold dots itself (an
    arm named ``filter_cut_0.25``): each way of joining the next steps into a key is tried,
    shortest first, until the rest of the path resolves."""
    if not steps:
        return value
    step, first_error = steps[0], None
    if isinstance(value, list) and step.lstrip("-").isdigit() and -len(value) <= int(step) < len(value):
        return _walk(value[int(step)], steps[1:], spec, where)
    if isinstance(value, dict):
        for j in range(1, len(steps) + 1):
            key = ".".join(steps[:j])
            if key in value:
                try:
                    return _walk(value[key], steps[j:], spec, where)
                except ValueError as err:
                    first_error = first_error or err
    raise first_error or ValueError(f"{spec!r}: no {step!r} {where}")


def quote(spec: str) -> str:
    """One measured number from a shipped results file, formatted for prose:
    ``"<name>:<dotted.path>[:<format>]"``, where ``<name>`` is a file of ``mingle/results`` or
    ``pretrained/<team>``, a shipped team's evaluation card. The path walks the JSON (list items
    by index); ``path/60`` divides by 60 (seconds to minutes). The format is Python's (``".3f"``
    by default for a float, ``"+.3f"``, ``".0%"``, ``",d"``). A two-number list (an interval)
    comes out as ``"[low, high]"`` in that format, and a string (e.g. ``"1/3"``) as it is. The
    book's ``{result}`` role and the README's generated tables read numbers this way, so prose
    never holds a number typed by hand.

    >>> quote("mappo_vs_ippo:episodes:d")
    '500'
    """
    parts = spec.split(":")
    if len(parts) not in (2, 3) or not all(parts[:2]):
        raise ValueError(f"a quote is '<results name>:<dotted.path>[:<format>]', got {spec!r}")
    name, path = parts[0], parts[1]
    path, _, divisor = path.partition("/")  # "seconds/60": minutes
    card = name.startswith("pretrained/")
    value: object = _card(name.removeprefix("pretrained/")) if card else benchmark_results(name)
    value = _walk(value, path.split("."), spec, f"at this point of {name}.json (path {path!r})")
    if divisor:
        try:
            value = value / float(divisor)
        except (TypeError, ValueError):
            raise ValueError(f"{spec!r}: cannot divide {value!r} by {divisor!r}") from None
    fmt = parts[2] if len(parts) == 3 else None
    return _format(value, fmt, spec)


def _card(team: str) -> dict:
    path = Path(str(resources.files("mingle").joinpath("pretrained", f"{team}.json")))
    if not path.is_file():
        raise ValueError(f"no shipped team called {team!r} (mingle/pretrained/{team}.json)")
    return json.loads(path.read_text())


def _format(value: object, fmt: str | None, spec: str) -> str:
    if isinstance(value, str) and fmt is None:  # a count already written as text, e.g. "1/3"
        return value
    if isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value):
        return f"[{_format(value[0], fmt, spec)}, {_format(value[1], fmt, spec)}]"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        shown = repr(value) if len(repr(value)) <= 60 else f"{type(value).__name__} {repr(value)[:50]}..."
        raise ValueError(f"{spec!r} is {shown}, not a number or an interval")
    if fmt is None:
        fmt = "d" if isinstance(value, int) else ".3f"
    try:
        return format(value, fmt).replace("-", "−")
    except ValueError as exc:
        raise ValueError(f"{spec!r}: format {fmt!r} does not apply to {value!r} ({exc})") from None
