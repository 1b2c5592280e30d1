"""Chapter 5 exercises: generalised advantage estimation by hand."""

from __future__ import annotations

import torch
from torch import Tensor

from . import Case, Exercise, register


def gae(rewards: Tensor, values: Tensor, next_values: Tensor, done: Tensor, gamma: float, lmbda: float) -> Tensor:
    """Advantages [T] of one trajectory: ``A_t = delta_t + gamma * lmbda * (1 - done_t) * A_{t+1}``
    with ``delta_t = r_t + gamma * (1 - done_t) * V(s_{t+1}) - V(s_t)``."""
    not_done = 1.0 - done.float()
    delta = rewards + gamma * not_done * next_values - values
    adv = torch.zeros_like(rewards)
    running = torch.zeros(())
    for t in reversed(range(rewards.shape[0])):
        running = delta[t] + gamma * lmbda * not_done[t] * running
        adv[t] = running
    return adv


_T = torch.tensor
_F, _TR = False, True
register(
    Exercise(
        "gae",
        gae,
        (
            # done is boolean, as the chapter says (and as TorchRL's flags are)
            Case((_T([1.0, 1.0]), _T([0.0, 0.0]), _T([0.0, 0.0]), _T([_F, _F]), 1.0, 1.0), "no critic, no discount"),
            Case((_T([0.0, 0.0, 1.0]), _T([0.5, 0.5, 0.5]), _T([0.5, 0.5, 0.0]), _T([_F, _F, _TR]), 0.9, 0.95), "ends"),
            Case(
                (
                    _T([1.0, 0.0, 1.0, 0.0]),
                    _T([0.2, 0.1, 0.3, 0.0]),
                    _T([0.1, 0.3, 0.0, 0.4]),
                    _T([_F, _F, _TR, _F]),
                    0.99,
                    0.9,
                ),
                "a reset midway",
            ),
        ),
        hint="work backwards from the last step; a done step must not look past itself; done is boolean: "
        "turn it into 0/1 with done.float() (1 - done fails on a boolean tensor)",
    )
)


def state_size(n_robots: int, n_doors: int, n_barriers: int, n_obstacles: int, time_left: bool = True) -> int:
    """Width of the global state a MAPPO critic reads: 8 numbers per robot (x, y in m, cos and
    sin of the heading, speed in m/s, turn rate in rad/s, goal x, y in m), 1 per door (open),
    1 per barrier (offset in m), 2 per obstacle (x, y in m) and, with ``time_left``, 1 for the
    share of the episode still to run."""
    return 8 * n_robots + n_doors + n_barriers + 2 * n_obstacles + int(time_left)


register(
    Exercise(
        "state_size",
        state_size,
        (
            Case((2, 0, 0, 0), "intersection, 2 robots: no doors, barriers or obstacles"),
            Case((4, 2, 0, 0), "doors, 4 robots: two doors"),
            Case((6, 2, 0, 2), "doors_clutter, 6 robots, 2 obstacles: x and y each"),
            Case((3, 0, 1, 0, False), "a barrier, and no time in the state"),
            Case((8, 1, 2, 3, True), "everything at once"),
        ),
        hint="8 per robot, 1 per door, 1 per barrier, 2 per obstacle, and 1 more for the time left when it is on",
    )
)
