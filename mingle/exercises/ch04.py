"""Chapter 4 exercises: the parts of the MAPPO training loop, one function each."""

from __future__ import annotations

import torch
from torch import Tensor

from . import Case, Exercise, register

OBS_KEY = ("agents", "observation")
STATE_KEY = "state"


def clipped_surrogate(log_prob: Tensor, old_log_prob: Tensor, advantage: Tensor, epsilon: float) -> Tensor:
    """PPO-Clip's policy loss (a scalar): ``-mean(min(r A, clip(r, 1 - eps, 1 + eps) A))`` with
    ``r = exp(log_prob - old_log_prob)``; all three tensors share one shape."""
    ratio = (log_prob - old_log_prob).exp()
    clipped = ratio.clamp(1.0 - epsilon, 1.0 + epsilon)
    return -torch.minimum(ratio * advantage, clipped * advantage).mean()


def expand_flags(team_flags: Tensor, n_agents: int) -> Tensor:
    """A team's flags [..., 1] copied to each robot, [..., n_agents, 1] (a view, no copy)."""
    return team_flags.unsqueeze(-2).expand(*team_flags.shape[:-1], n_agents, 1)


def critic_in_keys(algo: str) -> list:
    """What the critic reads: MAPPO the robot's observation and the global state, IPPO only
    the observation (the actor's own input)."""
    if algo == "mappo":
        return [OBS_KEY, STATE_KEY]
    if algo == "ippo":
        return [OBS_KEY]
    raise ValueError(f"algo must be 'mappo' or 'ippo', got {algo!r}")


def gae_with_truncation(
    reward: Tensor,
    value: Tensor,
    next_value: Tensor,
    terminated: Tensor,
    truncated: Tensor,
    gamma: float,
    lmbda: float,
) -> Tensor:
    """Advantages [T] of one robot's trajectory. The error bootstraps from ``V(s')`` unless the
    step terminated; the recursion stops at any episode end (terminated or truncated)."""
    done = (terminated | truncated).float()
    delta = reward + gamma * (1.0 - terminated.float()) * next_value - value
    adv = torch.zeros_like(reward)
    running = torch.zeros((), dtype=reward.dtype)
    for t in reversed(range(reward.shape[0])):
        running = delta[t] + gamma * lmbda * (1.0 - done[t]) * running
        adv[t] = running
    return adv


def normalise_advantage(adv: Tensor) -> Tensor:
    """Advantages [..., n_agents, 1] standardised over every dimension but the robots' (-2):
    each robot's column gets mean 0 and (unbiased) standard deviation 1."""
    dims = tuple(d for d in range(adv.ndim) if d != adv.ndim - 2)
    std = adv.std(dim=dims, keepdim=True).clamp_min(torch.finfo(torch.float).resolution)
    return (adv - adv.mean(dim=dims, keepdim=True)) / std


def gradient_steps(frames_per_batch: int, minibatch_size: int, epochs: int) -> int:
    """Optimiser steps per PPO iteration: ``epochs`` passes of whole minibatches (a remainder
    smaller than a minibatch is left out)."""
    return epochs * (frames_per_batch // minibatch_size)


_T = torch.tensor
_g = torch.Generator().manual_seed(4)
_LP, _OLD = torch.randn(6, 2, generator=_g) * 0.3, torch.randn(6, 2, generator=_g) * 0.3
_ADV = torch.randn(6, 2, generator=_g)

register(
    Exercise(
        "clipped_surrogate",
        clipped_surrogate,
        (
            Case((_T([0.5]), _T([0.0]), _T([2.0]), 0.2), "r = 1.65 > 1 + eps, A > 0: the gain is clipped"),
            Case((_T([-0.5]), _T([0.0]), _T([-1.0]), 0.2), "r = 0.61 < 1 - eps, A < 0: clipped too"),
            Case((_T([0.5]), _T([0.0]), _T([-1.0]), 0.2), "r > 1 + eps, A < 0: the min keeps the unclipped loss"),
            Case((_LP, _OLD, _ADV, 0.1), "a batch of 6 steps x 2 robots"),
        ),
        hint="r = exp(log_prob - old_log_prob); take the elementwise min of r*A and clamp(r)*A, then minus the mean",
    )
)
register(
    Exercise(
        "expand_flags",
        expand_flags,
        (
            Case((_T([[True], [False]]), 3), "2 environments, 3 robots"),
            Case((_T([[[False], [True]], [[True], [False]]]), 2), "[envs, time, 1]"),
        ),
        hint="add the robots' dimension in front of the last one, then expand it to n_agents",
    )
)
register(
    Exercise(
        "critic_in_keys",
        critic_in_keys,
        (Case(("ippo",), "IPPO"), Case(("mappo",), "MAPPO")),
        hint="keys are ('agents', 'observation') and 'state', in that order (the critic's network reads "
        "its inputs concatenated in the order of its in_keys); only the centralised critic may read the state",
    )
)
_F, _TR = False, True
register(
    Exercise(
        "gae_with_truncation",
        gae_with_truncation,
        (
            Case(
                (_T([1.0, 1.0]), _T([0.0, 0.0]), _T([0.0, 5.0]), _T([_F, _F]), _T([_F, _TR]), 1.0, 1.0),
                "a truncation at the end: bootstrap from V(s') = 5",
            ),
            Case(
                (_T([1.0, 1.0]), _T([0.0, 0.0]), _T([0.0, 5.0]), _T([_F, _TR]), _T([_F, _F]), 1.0, 1.0),
                "a termination at the end: nothing after it",
            ),
            Case(
                (
                    _T([0.5, 0.0, 1.0, 0.2]),
                    _T([0.3, 0.1, 0.4, 0.2]),
                    _T([0.1, 0.6, 0.7, 0.9]),
                    _T([_F, _F, _F, _F]),
                    _T([_F, _TR, _F, _F]),
                    0.9,
                    0.8,
                ),
                "truncated midway, then a new episode",
            ),
        ),
        hint="delta uses (1 - terminated) for V(s'); the recursion uses (1 - done), done = terminated or truncated",
    )
)
register(
    Exercise(
        "normalise_advantage",
        normalise_advantage,
        (
            Case((_T([[[1.0], [10.0]], [[3.0], [30.0]], [[2.0], [50.0]]]),), "3 steps, 2 robots of different scales"),
            Case((torch.randn(4, 5, 3, 1, generator=_g) * _T([1.0, 4.0, 0.5]).view(3, 1),), "[envs, time, robots, 1]"),
        ),
        hint="reduce over every dimension except -2 (the robots), with Tensor.std's default (unbiased) estimate",
    )
)
register(
    Exercise(
        "gradient_steps",
        gradient_steps,
        (
            Case((30_000, 3_000, 5), "the chapter's batch"),
            Case((6_000, 400, 30), "the TorchRL tutorial's"),
            Case((1_000, 300, 2), "a remainder is left out"),
        ),
        hint="each epoch takes frames_per_batch // minibatch_size minibatches",
    )
)
