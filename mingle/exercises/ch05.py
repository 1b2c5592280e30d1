"""Chapter 5 exercises: a deadlock term, from the stall clock up."""

from __future__ import annotations

import torch
from torch import Tensor

from . import Case, Exercise, register


def stall_clock(previous: Tensor, progress: Tensor, on_goal: Tensor, dt: float, min_progress: float) -> Tensor:
    """Seconds [B, N] each robot has been stalled: ``previous + dt`` when it is away from its
    goal and gained less than ``min_progress`` (m) this step, else 0."""
    stalled = ~on_goal & (progress < min_progress)
    return torch.where(stalled, previous + dt, torch.zeros_like(previous))


def deadlock(stalled_s: Tensor, on_goal: Tensor, window_s: float) -> Tensor:
    """The deadlock term before its weight, [B, N]: -1 where a robot away from its goal has
    been stalled for ``window_s`` seconds or more, 0 elsewhere."""
    return -(~on_goal & (stalled_s >= window_s)).float()


_T = torch.tensor
register(
    Exercise(
        "stall_clock",
        stall_clock,
        (
            Case((_T([[0.0, 0.0]]), _T([[0.0, 0.05]]), _T([[False, False]]), 0.1, 0.002), "one stalls, one drives"),
            Case((_T([[0.5, 0.5]]), _T([[0.0, 0.0]]), _T([[True, False]]), 0.1, 0.002), "on the goal resets"),
            Case((_T([[0.3], [0.2]]), _T([[-0.01], [0.001]]), _T([[False], [False]]), 0.1, 0.002), "backing off"),
        ),
        hint="a robot is stalled when it is NOT on its goal AND its progress is below min_progress",
    )
)
register(
    Exercise(
        "deadlock",
        deadlock,
        (
            Case((_T([[0.0, 3.5]]), _T([[False, False]]), 3.0), "one over the window"),
            Case((_T([[3.0, 9.0]]), _T([[False, True]]), 3.0), "exactly the window; on the goal"),
            Case((_T([[1.0], [4.0]]), _T([[False], [False]]), 2.0), "two environments"),
        ),
        hint="return a float tensor of 0 and -1 shaped like stalled_s; >= counts the window itself",
    )
)
