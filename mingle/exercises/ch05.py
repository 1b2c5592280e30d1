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
register(
    Exercise(
        "gae",
        gae,
        (
            Case((_T([1.0, 1.0]), _T([0.0, 0.0]), _T([0.0, 0.0]), _T([0, 0]), 1.0, 1.0), "no critic, no discount"),
            Case((_T([0.0, 0.0, 1.0]), _T([0.5, 0.5, 0.5]), _T([0.5, 0.5, 0.0]), _T([0, 0, 1]), 0.9, 0.95), "ends"),
            Case(
                (
                    _T([1.0, 0.0, 1.0, 0.0]),
                    _T([0.2, 0.1, 0.3, 0.0]),
                    _T([0.1, 0.3, 0.0, 0.4]),
                    _T([0, 0, 1, 0]),
                    0.99,
                    0.9,
                ),
                "a reset midway",
            ),
        ),
        hint="work backwards from the last step; a done step must not look past itself",
    )
)
