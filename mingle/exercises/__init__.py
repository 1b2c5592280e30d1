"""Automatic feedback for the chapters' code exercises.

Each chapter's exercises live in ``chNN.py`` beside this file: a reference solution and the
cases to try, registered with :func:`register` (the machinery lives in ``core.py``, which this
package re-exports; :func:`check` and its count of failed attempts are this module's). A code
exercise asks for a function; the check cell after it runs::

    goal_bearing = mingle.exercises.check("goal_bearing", goal_bearing)

which tries the learner's function on prepared cases and prints what happened: a pass,
"not implemented yet", or the first failing case with its input, the expected value
and what came back. Hints come in tiers (:data:`TIERS`), by the number of failed attempts at
that exercise in the running notebook: the first failure shows only what failed, the second
adds where to look, the third the fix. It returns the learner's function when every case
passes and the kit's reference implementation otherwise (saying so), so later cells always
run. The grader shows one fixed tier (``mingle.grading.FEEDBACK_TIER``) and says which.
"""

from __future__ import annotations

import os
from collections.abc import Callable

# Each chapter registers its exercises; own_parts comes in with the kit, as they do, so that no
# answer a grader watches is the first to load it.
from . import ch01, ch02, ch03, ch04, ch05, ch06, ch07, ch08, ch09, ch10, ch11, own_parts  # noqa: F401
from .core import (
    CHAPTER_OF,
    EXERCISES,
    STRICT_ENV,
    TIERS,
    Case,
    Exercise,
    Result,
    assess,
    register,
    solution,
)

FAILED_ATTEMPTS: dict[str, int] = {}  # exercise name -> failed checks in this process (the running notebook)


def check(name: str, fn: Callable) -> Callable:
    """Print feedback on ``fn`` and return the function later cells should use.

    A failure's hints come in tiers by this exercise's failed attempts in the running
    notebook (:data:`FAILED_ATTEMPTS`): the first shows what failed, the second adds where to
    look, the third and later add the fix. With ``MINGLE_STRICT_CHECKS=1`` (CI runs the
    instructor's notebooks so) a check that does not pass raises ``AssertionError``, so a
    broken reference solution cannot slip by.
    """
    result = assess(name, fn, tier=1)
    if result.status == "failed":
        FAILED_ATTEMPTS[name] = FAILED_ATTEMPTS.get(name, 0) + 1
        result = result.at_tier(min(FAILED_ATTEMPTS[name], len(TIERS)))
    print(result.message)
    if result.passed:
        return fn
    if os.environ.get(STRICT_ENV, "0") == "1":
        raise AssertionError(f"strict checks: {result.message}")
    print("  Later cells use the kit's reference implementation until this passes.")
    return EXERCISES[name].solution


__all__ = [
    "CHAPTER_OF",
    "EXERCISES",
    "FAILED_ATTEMPTS",
    "STRICT_ENV",
    "TIERS",
    "Case",
    "Exercise",
    "Result",
    "assess",
    "check",
    "register",
    "solution",
]
