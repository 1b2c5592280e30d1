"""Chapter 10 exercise: a shaping term of your own, written on the world's tensors."""

from __future__ import annotations

import math

import torch
from torch import Tensor

from .core import Case, Exercise, register


def facing_goal(pos: Tensor, heading: Tensor, goal: Tensor, on_goal: Tensor) -> Tensor:
    """``cos`` of the angle between each robot's heading and the direction to its goal, [B, N]:
    1 facing the goal, -1 facing away; 0 for a robot on its goal (``pos``, ``goal`` [B, N, 2] m,
    ``heading`` [B, N] rad, ``on_goal`` [B, N] bool)."""
    d = goal - pos
    bearing = torch.atan2(d[..., 1], d[..., 0])  # world frame
    return torch.where(on_goal, torch.zeros_like(heading), torch.cos(bearing - heading))


_T = torch.tensor
register(
    Exercise(
        "facing_goal",
        facing_goal,
        (
            Case(
                (
                    _T([[[0.0, 0.0], [1.0, 0.0]]]),
                    _T([[0.0, 0.0]]),
                    _T([[[1.0, 0.0], [0.0, 0.0]]]),
                    _T([[False, False]]),
                ),
                "one faces its goal, one faces away",
            ),
            Case(
                (_T([[[0.0, 0.0]]]), _T([[math.pi / 2]]), _T([[[1.0, 0.0]]]), _T([[False]])),
                "facing +y, goal along +x",
            ),
            Case(
                (_T([[[0.5, 0.5]]]), _T([[1.0]]), _T([[[0.55, 0.5]]]), _T([[True]])),
                "on its goal",
            ),
            Case(
                (
                    _T([[[0.0, 0.0], [-1.0, 1.0]], [[2.0, -1.0], [0.0, 0.0]]]),
                    _T([[math.pi / 4, -2.0], [3.0, 0.0]]),
                    _T([[[1.0, 1.0], [0.0, 0.0]], [[1.0, -1.0], [0.0, 0.0]]]),
                    _T([[False, False], [False, True]]),
                ),
                "two environments of two robots",
            ),
        ),
        where="the goal's direction in the world frame against the heading, and robots already on their goal",
        hint="the goal's direction is atan2(dy, dx) of goal - pos; compare it with the heading, and "
        "use torch.where to give robots on their goal 0",
    )
)
