"""Chapter 2 exercises: reading rewards out of a multi-agent rollout."""

from __future__ import annotations

import torch
from torch import Tensor

from . import Case, Exercise, register


def team_return(rewards: Tensor, gamma: float) -> float:
    """Discounted return of rewards [T, n_agents], averaged over the agents."""
    discount = gamma ** torch.arange(rewards.shape[0], dtype=rewards.dtype)
    return float((discount[:, None] * rewards).sum(0).mean())


register(
    Exercise(
        "team_return",
        team_return,
        (
            Case((torch.tensor([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]), 1.0), "gamma = 1"),
            Case((torch.tensor([[1.0, 2.0], [0.5, 0.0], [0.0, 4.0]]), 0.9), "gamma = 0.9"),
            Case((torch.zeros(4, 3), 0.99), "nothing earned"),
        ),
        hint="rewards is [T, n_agents]; sum gamma**t * reward over t, then average over the agents",
    )
)


def returns_to_go(rewards: Tensor, done: Tensor, gamma: float) -> Tensor:
    """Discounted reward-to-go of rewards [T, n_agents]; it restarts after each step where done [T] is true."""
    out = torch.zeros_like(rewards)
    future = torch.zeros_like(rewards[0])
    for t in reversed(range(rewards.shape[0])):
        future = rewards[t] + gamma * future * (~done[t]).to(rewards.dtype)
        out[t] = future
    return out


register(
    Exercise(
        "returns_to_go",
        returns_to_go,
        (
            Case(
                (torch.tensor([[1.0, 0.0], [0.0, 1.0], [1.0, 1.0]]), torch.tensor([False, False, True]), 1.0),
                "gamma = 1, one episode",
            ),
            Case(
                (torch.tensor([[1.0, 2.0], [0.5, 0.0], [0.0, 4.0]]), torch.tensor([False, False, False]), 0.9),
                "gamma = 0.9, episode runs on",
            ),
            Case(
                (
                    torch.tensor([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]]),
                    torch.tensor([False, True, False, True]),
                    0.5,
                ),
                "an episode ends at step 1",
            ),
        ),
        hint="loop t backwards: G_t = r_t + gamma * G_{t+1}, keeping G_{t+1} only where done[t] is false",
    )
)
