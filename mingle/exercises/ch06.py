"""Chapter 6 exercises: deadlock terms, from the stall clock up to net progress over a window,
and the discounted return of a trajectory under potential-based shaping."""

from __future__ import annotations

import torch
from torch import Tensor

from ..world.metrics import stall_clock  # the reference is the kit's own clock
from .core import Case, Exercise, register


def deadlock(stalled_s: Tensor, on_goal: Tensor, window_s: float) -> Tensor:
    """The deadlock term before its weight, [B, N]: -1 where a robot away from its goal has
    been stalled for ``window_s`` seconds or more, 0 elsewhere."""
    return -(~on_goal & (stalled_s >= window_s)).float()


def net_deadlock(dist_window: Tensor, on_goal: Tensor, min_net: float) -> Tensor:
    """The windowed deadlock term before its weight, [B, N]: -1 where a robot away from its
    goal is less than ``min_net`` metres closer to it than at the start of the window, 0
    elsewhere. ``dist_window`` [B, N, W + 1] holds the distances to the goal (m), oldest first."""
    net = dist_window[..., 0] - dist_window[..., -1]
    return -(~on_goal & (net < min_net)).float()


def shaped_return(rewards: Tensor, potentials: Tensor, gamma: float, terminal: bool) -> Tensor:
    """Discounted shaped return [...] of trajectories ``rewards`` [..., T] with potentials
    ``potentials`` [..., T + 1] (Phi_0 .. Phi_T): ``sum_t gamma^t (r_t + gamma Phi_{t+1} - Phi_t)``,
    with ``Phi_T`` taken as 0 when the trajectory ends in a ``terminal`` state."""
    phi = potentials.clone()
    if terminal:
        phi[..., -1] = 0.0  # nothing follows a terminal state, so its potential is 0
    steps = rewards.shape[-1]
    discount = gamma ** torch.arange(steps, dtype=rewards.dtype)
    return ((rewards + gamma * phi[..., 1:] - phi[..., :-1]) * discount).sum(-1)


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
        where="when the clock resets: on the goal, or with enough progress",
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
        where="the output's dtype and values, and a robot stalled for exactly the window",
        hint="return a float tensor of 0 and -1 shaped like stalled_s; >= counts the window itself",
    )
)
register(
    Exercise(
        "net_deadlock",
        net_deadlock,
        (
            Case(
                (_T([[[1.0, 0.9, 1.0, 0.9, 1.0], [1.0, 0.95, 0.9, 0.85, 0.8]]]), _T([[False, False]]), 0.06),
                "one rocks, one drives",
            ),
            Case(
                (_T([[[0.05, 0.05, 0.05, 0.05, 0.05], [0.5, 0.6, 0.7, 0.8, 0.9]]]), _T([[True, False]]), 0.06),
                "on the goal; backing away",
            ),
            Case((_T([[[0.5, 0.52, 0.5]], [[0.5, 0.45, 0.4]]]), _T([[False], [False]]), 0.06), "two environments"),
        ),
        where="which two entries of the window the net progress compares",
        hint="net progress is how much closer the robot is now than at the oldest entry, however it moved in between",
    )
)
register(
    Exercise(
        "shaped_return",
        shaped_return,
        (
            Case(
                (_T([1.0, 0.0, 2.0]), _T([0.0, 0.0, 0.0, 0.0]), 0.9, False), "no shaping: the plain discounted return"
            ),
            Case((_T([0.0, 0.0]), _T([-2.0, -1.0, -0.5]), 0.9, False), "cut off by a time limit: Phi_T counts"),
            Case((_T([0.0, 0.0]), _T([-2.0, -1.0, -0.5]), 0.9, True), "ends in a terminal: Phi_T is 0"),
            Case(
                (_T([[1.0, 0.0, 0.0, 1.0], [0.0, 1.0, 1.0, 0.0]]), _T([[-1.0, 2.0, -3.0, 0.5, 4.0]] * 2), 0.5, True),
                "two trajectories at once, a terminal at the end",
            ),
            Case((_T([0.5, 0.5, 0.5]), _T([1.0, 3.0, -2.0, 5.0]), 1.0, False), "no discount"),
        ),
        where="the gamma in front of Phi_{t+1}, and the last potential when the trajectory ends in a terminal state",
        hint="shape first, r_t + gamma * Phi_{t+1} - Phi_t, then discount by gamma**t and sum; "
        "at a terminal use 0 for the last potential",
    )
)
