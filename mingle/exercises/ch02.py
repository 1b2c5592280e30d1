"""Chapter 2 exercises: reading rewards out of a multi-agent rollout, and the core of an environment's step."""

from __future__ import annotations

import torch
from torch import Tensor

from .core import Case, Exercise, register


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
        where="the discount of step t, and which dimension of rewards is the agents'",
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
        where="what happens to the future return at a step where done is true",
        hint="loop t backwards: G_t = r_t + gamma * G_{t+1}, keeping G_{t+1} only where done[t] is false",
    )
)


def step_outcome(
    dist: Tensor, prev_dist: Tensor, step_count: Tensor, max_steps: int, goal_radius: float
) -> tuple[Tensor, Tensor, Tensor, Tensor]:
    """The core of a multi-robot ``_step``: each robot's reward and the team's episode flags.

    ``dist`` and ``prev_dist`` are [E, N] distances (m) from each robot to its goal after and
    before the step; ``step_count`` [E] counts the steps since the last reset, this one
    included. Returns ``(reward, terminated, truncated, done)``: the progress reward
    ``prev_dist - dist`` as [E, N, 1] (m), and three bool [E, 1] team flags: terminated when
    every robot is within ``goal_radius`` (m) of its goal, truncated when ``step_count``
    reaches ``max_steps`` (whatever terminated says, as TorchRL's ``StepCounter`` does), and
    ``done = terminated | truncated``.
    """
    reward = (prev_dist - dist).unsqueeze(-1)  # the agent dimension stays second: [E, N, 1]
    terminated = (dist < goal_radius).all(dim=-1, keepdim=True)  # the task itself is over
    truncated = (step_count >= max_steps).unsqueeze(-1)  # only the clock ran out
    return reward, terminated, truncated, terminated | truncated


_MAX_STEPS, _GOAL_RADIUS = 5, 0.1

register(
    Exercise(
        "step_outcome",
        step_outcome,
        (
            Case(
                (
                    torch.tensor([[1.0, 0.5, 0.8], [0.3, 0.2, 0.9]]),
                    torch.tensor([[1.1, 0.5, 0.9], [0.35, 0.3, 0.85]]),
                    torch.tensor([2, 3]),
                    _MAX_STEPS,
                    _GOAL_RADIUS,
                ),
                "2 worlds of 3 robots, mid-episode",
            ),
            Case(
                (
                    torch.tensor([[1.0, 0.5, 0.8], [0.3, 0.2, 0.9]]),
                    torch.tensor([[1.0, 0.6, 0.8], [0.3, 0.25, 0.9]]),
                    torch.tensor([5, 4]),
                    _MAX_STEPS,
                    _GOAL_RADIUS,
                ),
                "world 0 reaches the time limit",
            ),
            Case(
                (
                    torch.tensor([[0.05, 0.02, 0.4], [0.05, 0.02, 0.09]]),
                    torch.tensor([[0.1, 0.05, 0.5], [0.1, 0.1, 0.12]]),
                    torch.tensor([3, 3]),
                    _MAX_STEPS,
                    _GOAL_RADIUS,
                ),
                "world 1's whole team is on its goals, world 0 has two of three",
            ),
            Case(
                (
                    torch.tensor([[0.05, 0.02, 0.09], [0.5, 0.02, 0.09]]),
                    torch.tensor([[0.1, 0.05, 0.1], [0.6, 0.05, 0.1]]),
                    torch.tensor([5, 5]),
                    _MAX_STEPS,
                    _GOAL_RADIUS,
                ),
                "world 0 finishes on the very step of the time limit",
            ),
        ),
        where="the shapes of the four outputs ([E, N, 1] and [E, 1]) and what truncated says at the time limit",
        hint=(
            "reward: prev_dist - dist with a trailing 1, [E, N, 1]; terminated: every robot within "
            "goal_radius, [E, 1]; truncated: step_count >= max_steps, [E, 1], even if terminated; "
            "done: terminated | truncated"
        ),
    )
)
