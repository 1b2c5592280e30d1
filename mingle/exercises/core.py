"""The machinery of the chapters' checks: :class:`Exercise` with its cases (:class:`Case`), the
registry (:func:`register`, :data:`EXERCISES`), trying a function (:func:`assess`), the tiered
hints (:data:`TIERS`).

The chapter modules (``chNN.py``) import it to register their exercises; the package
(``mingle.exercises``) re-exports it, imports every chapter, so that the registry is full
wherever it is read, and holds the check cell's ``check`` with the running notebook's count of
failed attempts.
"""

from __future__ import annotations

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
    """An exercise: its reference solution, the cases to try, a tolerance, and its hints.

    A failed check gives its hints in tiers, by the learner's failed attempts at it so far
    (:data:`TIERS`): first only what failed (the case, its input, the expected value, what came
    back), then ``where`` to look, then ``hint``, the fix.
    """

    name: str
    solution: Callable
    cases: tuple[Case, ...]
    atol: float = 1e-4
    hint: str = ""  # tier 3: the fix
    where: str = ""  # tier 2: where to look (without it, a pointer to the failing case and the docstring)
    # How one case is tried, ``run(fn, args)``; None: ``fn(*args)``. A built part's check builds
    # the part with ``fn`` and returns its outputs on fixed inputs with fixed weights (tensors),
    # so that the grader, which stores answers as data, compares them too.
    run: Callable | None = None


TIERS = ("what failed", "where to look", "the fix")


EXERCISES: dict[str, Exercise] = {}


CHAPTER_OF: dict[str, str] = {}  # exercise name -> the module that registered it (mingle.exercises.chNN)


def register(exercise: Exercise) -> Exercise:
    """Add ``exercise`` to the registry, under the chapter module that registers it (its
    reference may live elsewhere in the kit, as ``stall_clock`` does)."""
    EXERCISES[exercise.name] = exercise
    CHAPTER_OF[exercise.name] = sys._getframe(1).f_globals["__name__"]
    return exercise


def _rounded(x: Any) -> Any:
    """Floats to 6 significant digits, inside lists, tuples and dicts, so that float32 inputs
    read as typed (0.3, not 0.30000001192092896) and values that differ by more than a check's
    tolerance still read differently."""
    if isinstance(x, float):
        return float(f"{x:.6g}")
    if isinstance(x, (list, tuple)):
        return type(x)(_rounded(v) for v in x)
    if isinstance(x, dict):
        return {k: _rounded(v) for k, v in x.items()}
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
    if isinstance(value, (tuple, list)) and any(isinstance(v, torch.Tensor) for v in value):  # a part's outputs
        inside = ", ".join(_show(v) for v in value)
        return f"({inside})" if isinstance(value, tuple) else f"[{inside}]"
    return repr(_rounded(value))


def _same(a: Any, b: Any, atol: float) -> bool:
    if isinstance(b, torch.Tensor):
        a = torch.as_tensor(a, dtype=b.dtype) if not isinstance(a, torch.Tensor) else a
        return a.shape == b.shape and bool(torch.allclose(a.to(b.dtype), b, atol=atol, equal_nan=True))
    if isinstance(b, (tuple, list)):
        if isinstance(a, torch.Tensor) and a.dim() == 1:  # (low, high) as a tensor of two numbers
            a = a.tolist()
        return (
            isinstance(a, (tuple, list))
            and len(a) == len(b)
            and all(_same(x, y, atol) for x, y in zip(a, b, strict=True))
        )
    if isinstance(b, float):
        if isinstance(a, torch.Tensor) and a.numel() == 1 and a.dim() == 0:  # a 0-d tensor is a number
            a = a.item()
        return isinstance(a, (int, float)) and not isinstance(a, bool) and abs(a - b) <= atol
    return a == b


def _diagnosis(got: Any, expected: Any) -> str:
    """What differs, when it is more than the values: a shape, a dtype, a type, or the order of
    entries (of the first entry that differs so, inside a tuple); "" when only values differ."""
    try:
        return _differs(got, expected)
    except Exception:  # an answer too odd to describe still gets its input, expected and got
        return ""


def _differs(got: Any, expected: Any) -> str:
    if isinstance(expected, torch.Tensor) and isinstance(got, torch.Tensor):
        if got.shape != expected.shape:
            return f"shape {tuple(got.shape)} where {tuple(expected.shape)} is expected"
        if (got.dtype == torch.bool) != (expected.dtype == torch.bool):
            return f"dtype {got.dtype} where {expected.dtype} is expected"
        return ""
    if isinstance(expected, (list, tuple)) and isinstance(got, (list, tuple)):
        if len(got) != len(expected):
            return f"{len(got)} entries where {len(expected)} are expected"
        shown, wanted = [repr(g) for g in got], [repr(e) for e in expected]
        if shown != wanted and sorted(shown) == sorted(wanted):
            return "the same entries in another order: the order matters here"
        inner = ((k, _differs(g, e)) for k, (g, e) in enumerate(zip(got, expected, strict=True)))
        return next((f"entry {k}: {d}" for k, d in inner if d), "")
    numbers = (int, float, torch.Tensor)  # a one-number tensor compares as the number it holds
    if type(got) is not type(expected) and not (isinstance(got, numbers) and isinstance(expected, (int, float))):
        return f"a {type(got).__name__} where a {type(expected).__name__} is expected"
    return ""


@dataclass
class Result:
    """The outcome of a check: ``status`` is "passed", "not implemented" or "failed".

    A failure's ``message`` holds its hints up to ``tier`` (1 to 3, :data:`TIERS`);
    :meth:`at_tier` gives the same failure at another tier without running the function again.
    """

    status: str
    message: str
    tier: int = 0  # 0 where there are no hints (a pass, not implemented, a crash)
    base: str = ""  # tier 1's lines: what failed
    hints: tuple[str, ...] = ()  # the lines tiers 2 and 3 add: where to look, the fix

    @property
    def passed(self) -> bool:
        return self.status == "passed"

    def at_tier(self, tier: int) -> Result:
        """The same failure with its hints up to ``tier`` (1: what failed, 2: + where to look,
        3: + the fix); a result without hints comes back as it is."""
        if not 1 <= tier <= len(TIERS):
            raise ValueError(f"tier must be 1 to {len(TIERS)}, got {tier}")
        if not self.base:
            return self
        lines = [self.base, *self.hints[: tier - 1], _tier_note(tier)]
        return Result(self.status, "\n".join(lines), tier, self.base, self.hints)


def _tier_note(tier: int) -> str:
    """The line that says which hints a failure shows and how to get the next."""
    shown = f"  hints:    tier {tier} of {len(TIERS)} ({', '.join(TIERS[:tier])})"
    if tier < len(TIERS):
        return f"{shown}; check again after a change: the next failed attempt adds {TIERS[tier]}."
    return shown + "."


def _failure(name: str, ex: Exercise, i: int, got: Any, expected: Any, tier: int) -> Result:
    """Case ``i``'s failure: what failed, then its hints by tier."""
    case = ex.cases[i]
    lines = [
        f"{name}: case {i + 1} of {len(ex.cases)} failed ({case.note}).",
        f"  input:    {', '.join(_show(a) for a in case.args)}",
        f"  expected: {_show(expected)}",
        f"  got:      {_show(got)}",
    ]
    diagnosis = _diagnosis(got, expected)
    if diagnosis:
        lines.append(f"  differs:  {diagnosis}")
    where = ex.where or f"what the exercise asks for the case above ({case.note}), and the function's docstring"
    hints = (f"  look at:  {where}", f"  hint:     {ex.hint}" if ex.hint else "  hint:     (none for this exercise)")
    return Result("failed", "", 0, "\n".join(lines), hints).at_tier(tier)


def _try(ex: Exercise, fn: Callable, args: tuple) -> Any:
    """``fn`` on one case's arguments, through the exercise's ``run`` where it has one."""
    return fn(*args) if ex.run is None else ex.run(fn, args)


def assess(name: str, fn: Callable, tier: int = len(TIERS)) -> Result:
    """Run ``fn`` on every case of exercise ``name`` and describe the first problem, with the
    hints up to ``tier`` (every tier unless told; the check cell picks the tier by attempts)."""
    if name not in EXERCISES:
        raise ValueError(f"unknown exercise {name!r}; known: {sorted(EXERCISES)}")
    if not 1 <= tier <= len(TIERS):
        raise ValueError(f"tier must be 1 to {len(TIERS)}, got {tier}")
    ex = EXERCISES[name]
    for i, case in enumerate(ex.cases):
        expected = _try(ex, ex.solution, case.args)
        try:
            got = fn(*case.args) if getattr(fn, "recorded", False) else _try(ex, fn, case.args)  # a grader's replay
        except NotImplementedError:
            return Result("not implemented", f"{name}: not implemented yet.")
        except Exception as err:  # the learner's bug, reported rather than raised
            return Result("failed", f"{name}: case {i + 1} ({case.note}) raised {type(err).__name__}: {err}")
        try:
            same = bool(_same(got, expected, ex.atol))
        except Exception:  # e.g. a tensor of the wrong size where a number was expected
            same = False
        if not same:
            return _failure(name, ex, i, got, expected, tier)
    return Result("passed", f"{name}: all {len(ex.cases)} cases passed.")


STRICT_ENV = "MINGLE_STRICT_CHECKS"


def solution(name: str) -> Callable:
    """The kit's reference implementation of exercise ``name``."""
    return EXERCISES[name].solution
