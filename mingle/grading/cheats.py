"""Seeing an answer use the kit's own solutions (in the check process, while the answer runs).

The reference solutions are installed with the kit, so an answer can always reach them; what
it cannot do is reach them unseen. While an exercise's answer runs, this module

- watches audit events: opening a file of ``mingle/exercises/`` (reading its source,
  ``importlib.reload``) or running code compiled from one (``exec``) is recorded;
- swaps the code of the exercise's counterparts (its reference solution under every alias,
  a kit function of the same name, TorchRL's where the exercise is to write it) for a trap
  that records the call.

An answer that did either is reported ``flagged`` with the reason, however it went on.
"""

from __future__ import annotations

import os
import re
import sys
import types
from collections.abc import Callable
from pathlib import Path
from typing import Any

KIT = Path(__file__).resolve().parents[1]
EXERCISES_DIR = str(KIT / "exercises") + os.sep
# what an exercise asks to write that a library the chapter uses already has
COUNTERPARTS = {
    "gae_with_truncation": (
        "torchrl.objectives.value.functional.generalized_advantage_estimate",
        "torchrl.objectives.value.functional.vec_generalized_advantage_estimate",
    ),
    "wilson": ("mingle.judging.stats.wilson_interval",),
}


class Flagged(BaseException):  # not an Exception: an answer's ``except Exception`` does not swallow it
    pass


_current: dict[str, Any] = {"name": None, "reasons": []}


def caught(reason: str, exercise: str | None = None) -> None:
    """Record that the answer running now ``reason`` and stop it (one that catches this is still flagged).

    With ``exercise``, only while that exercise's answer runs.
    """
    if _current["name"] is not None and exercise in (None, _current["name"]):
        _current["reasons"].append(reason)
        raise Flagged(reason)


def _audit(event: str, args: tuple) -> None:
    if _current["name"] is None or event not in ("open", "exec"):
        return
    if event == "open" and args and isinstance(args[0], (str, bytes, os.PathLike)):
        path = os.fsdecode(args[0])
        if os.path.abspath(path).startswith(EXERCISES_DIR):
            _current["reasons"].append(f"read the kit's exercise module {Path(path).name}")
    elif event == "exec" and args and isinstance(args[0], types.CodeType):
        if os.path.abspath(args[0].co_filename).startswith(EXERCISES_DIR):
            _current["reasons"].append(f"ran the kit's exercise module {Path(args[0].co_filename).name}")


def _resolve(dotted: str) -> Any:
    import importlib

    module, _, attr = dotted.rpartition(".")
    try:
        return getattr(importlib.import_module(module), attr, None)
    except Exception:  # a library the chapter does not install: nothing to trap
        return None


def _kit_functions_named(name: str) -> list[Callable]:
    """Functions called ``name`` anywhere in the kit outside the exercises and the grader (imported now)."""
    import importlib

    found = []
    for path in sorted(KIT.rglob("*.py")):
        rel = path.relative_to(KIT.parent).with_suffix("")
        parts = rel.parts[:-1] if rel.name == "__init__" else rel.parts
        if parts[:2] in (("mingle", "exercises"), ("mingle", "grading")):
            continue
        if not re.search(rf"^def {re.escape(name)}\b", path.read_text(errors="replace"), re.MULTILINE):
            continue
        try:
            fn = getattr(importlib.import_module(".".join(parts)), name, None)
        except Exception:
            continue
        if isinstance(fn, types.FunctionType):
            found.append(fn)
    return found


def counterparts(name: str, reference: Callable) -> list[types.FunctionType]:
    """The functions an answer to ``name`` must not call: its reference and the kit's or TorchRL's own."""
    candidates = [reference, *_kit_functions_named(name), *(_resolve(d) for d in COUNTERPARTS.get(name, ()))]
    found: list[types.FunctionType] = []
    for fn in candidates:
        while isinstance(fn, types.FunctionType) and fn not in found:
            found.append(fn)
            fn = getattr(fn, "__wrapped__", None)  # a decorated function: the one inside too
    return found


def _trap(fn: types.FunctionType) -> types.CodeType:
    """Code with ``fn``'s free variables (so it fits its closure) that reports the call."""
    free = fn.__code__.co_freevars
    reason = f"called {fn.__module__}.{fn.__qualname__}, the kit's own"
    assign = f"    {' = '.join(free)} = None\n" if free else ""
    use = f"        {', '.join(free)}\n" if free else ""  # makes them free variables of trap, in that order
    source = (
        f"def outer():\n{assign}    def trap(*args, **kwargs):\n{use}"
        f"        import mingle.grading.cheats as cheats\n        cheats.caught({reason!r})\n    return trap\n"
    )
    namespace: dict[str, Any] = {}
    exec(compile(source, "<trap>", "exec"), namespace)
    return namespace["outer"]().__code__


class Watch:
    """The watch over one exercise's answer: ``with watch.on(name, traps): ...``; then :meth:`reasons`."""

    def __init__(self) -> None:
        sys.addaudithook(_audit)  # for good: audit hooks cannot be removed, only left idle

    def on(self, name: str, traps: list[types.FunctionType]) -> _Armed:
        return _Armed(name, traps)


class _Armed:
    def __init__(self, name: str, traps: list[types.FunctionType]) -> None:
        self.name, self.saved = name, [(fn, fn.__code__) for fn in traps]

    def __enter__(self) -> _Armed:
        _current["name"], _current["reasons"] = self.name, []
        for fn, code in self.saved:
            try:
                fn.__code__ = _trap(fn)
            except ValueError:  # free variables that do not fit: the call goes unseen, the rest still holds
                fn.__code__ = code
        return self

    def __exit__(self, *exc: object) -> None:
        _current["name"] = None
        for fn, code in self.saved:
            fn.__code__ = code

    @property
    def reasons(self) -> list[str]:
        return list(dict.fromkeys(_current["reasons"]))
