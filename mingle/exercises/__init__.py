"""Automatic feedback for the chapters' code exercises.

Each chapter's exercises live in ``chNN.py`` beside this file: a reference solution and the
cases to try, registered with :func:`register`. A code exercise asks for a function; the
check cell after it runs::

    goal_bearing = mingle.exercises.check("goal_bearing", goal_bearing)

which tries the learner's function on prepared cases and prints what happened: a pass,
"not implemented yet", or the first failing case with its input, the expected value
and what came back. It returns the learner's function when every case passes and the
kit's reference implementation otherwise (saying so), so later cells always run.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import torch


@dataclass(frozen=True)
class Case:
    """One input (positional arguments) and a description for the feedback."""

    args: tuple
    note: str = ""


@dataclass(frozen=True)
class Exercise:
    """An exercise: its reference solution, the cases to try, and a tolerance."""

    name: str
    solution: Callable
    cases: tuple[Case, ...]
    atol: float = 1e-4
    hint: str = ""


EXERCISES: dict[str, Exercise] = {}


CHAPTER_OF: dict[str, str] = {}  # exercise name -> the module that registered it (mingle.exercises.chNN)


def register(exercise: Exercise) -> Exercise:
    """Add ``exercise`` to the registry, under the chapter module that registers it (its
    reference may live elsewhere in the kit, as ``stall_clock`` does)."""
    EXERCISES[exercise.name] = exercise
    CHAPTER_OF[exercise.name] = sys._getframe(1).f_globals["__name__"]
    return exercise


def _rounded(x: Any) -> Any:
    """Floats to 4 significant digits, inside lists and tuples, so that float32 inputs read as
    typed (0.3, not 0.30000001192092896)."""
    if isinstance(x, float):
        return float(f"{x:.4g}")
    if isinstance(x, (list, tuple)):
        return type(x)(_rounded(v) for v in x)
    return x


def _show(value: Any) -> str:
    """A value for feedback: a small tensor as its shape and rounded entries.

    >>> _show(torch.tensor([0.3, 1.0]))
    'tensor(2,) [0.3, 1.0]'
    """
    if isinstance(value, torch.Tensor):
        if value.numel() > 12:
            return f"tensor{tuple(value.shape)}"
        return f"tensor{tuple(value.shape)} {_rounded(value.tolist())}"
    return repr(_rounded(value))


def _same(a: Any, b: Any, atol: float) -> bool:
    if isinstance(b, torch.Tensor):
        a = torch.as_tensor(a, dtype=b.dtype) if not isinstance(a, torch.Tensor) else a
        return a.shape == b.shape and bool(torch.allclose(a.to(b.dtype), b, atol=atol, equal_nan=True))
    if isinstance(b, (tuple, list)):
        return (
            isinstance(a, (tuple, list))
            and len(a) == len(b)
            and all(_same(x, y, atol) for x, y in zip(a, b, strict=True))
        )
    if isinstance(b, float):
        return isinstance(a, (int, float)) and abs(a - b) <= atol
    return a == b


@dataclass
class Result:
    """The outcome of a check: ``status`` is "passed", "not implemented" or "failed"."""

    status: str
    message: str

    @property
    def passed(self) -> bool:
        return self.status == "passed"


def assess(name: str, fn: Callable) -> Result:
    """Run ``fn`` on every case of exercise ``name`` and describe the first problem."""
    if name not in EXERCISES:
        raise ValueError(f"unknown exercise {name!r}; known: {sorted(EXERCISES)}")
    ex = EXERCISES[name]
    for i, case in enumerate(ex.cases):
        expected = ex.solution(*case.args)
        try:
            got = fn(*case.args)
        except NotImplementedError:
            return Result("not implemented", f"{name}: not implemented yet.")
        except Exception as err:  # the learner's bug, reported rather than raised
            return Result("failed", f"{name}: case {i + 1} ({case.note}) raised {type(err).__name__}: {err}")
        try:
            same = bool(_same(got, expected, ex.atol))
        except Exception:  # e.g. a tensor of the wrong size where a number was expected
            same = False
        if not same:
            args = ", ".join(_show(a) for a in case.args)
            lines = [
                f"{name}: case {i + 1} of {len(ex.cases)} failed ({case.note}).",
                f"  input:    {args}",
                f"  expected: {_show(expected)}",
                f"  got:      {_show(got)}",
            ]
            if ex.hint:
                lines.append(f"  hint:     {ex.hint}")
            return Result("failed", "\n".join(lines))
    return Result("passed", f"{name}: all {len(ex.cases)} cases passed.")


STRICT_ENV = "MINGLE_STRICT_CHECKS"


def check(name: str, fn: Callable) -> Callable:
    """Print feedback on ``fn`` and return the function later cells should use.

    With ``MINGLE_STRICT_CHECKS=1`` (CI runs the instructor's notebooks so) a check that
    does not pass raises ``AssertionError``, so a broken reference solution cannot slip by.
    """
    result = assess(name, fn)
    print(result.message)
    if result.passed:
        return fn
    if os.environ.get(STRICT_ENV, "0") == "1":
        raise AssertionError(f"strict checks: {result.message}")
    print("  Later cells use the kit's reference implementation until this passes.")
    return EXERCISES[name].solution


def solution(name: str) -> Callable:
    """The kit's reference implementation of exercise ``name``."""
    return EXERCISES[name].solution


from . import ch01, ch02, ch03, ch04, ch05, ch06, ch07, ch08, ch09, ch10, ch11  # noqa: E402,F401  (each registers its exercises)
