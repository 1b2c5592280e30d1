"""Evaluation with decentralised execution: each robot acts on its own observation only."""

from __future__ import annotations

import math

import torch
from tensordict import TensorDictBase
from torchrl.envs import EnvBase, ExcludeTransform, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type

from ..env import scenario_of
from ..world.metrics import summarize
from .models import STATE_KEY


def without_state(env: EnvBase) -> TransformedEnv:
    """``env`` with the global ``"state"`` removed from everything it returns."""
    return TransformedEnv(env, ExcludeTransform(STATE_KEY), auto_unwrap=False)


def evaluate(
    policy,
    env: EnvBase,
    n_episodes: int = 200,
    seed: int = 10_000,
    max_steps: int | None = None,
    deterministic: bool = True,
) -> dict:
    """Metrics of ``policy`` over ``n_episodes`` episodes of ``env`` (one per environment per round).

    The global state is stripped before the policy sees anything, actions are the mode of
    the policy's distribution (or samples from it, with ``deterministic=False``: the noise
    can break symmetric stand-offs), and round ``k`` reseeds the env with ``seed + k`` (choose
    seeds the training never used). Returns :func:`mingle.summarize`'s dictionary
    (success rate, returns, time-to-goal, collisions by type, collision-free rate, idle
    and blocked robots, deadlock rate) for exactly ``n_episodes`` episodes.
    """
    if not isinstance(n_episodes, int) or n_episodes < 1:
        raise ValueError(f"n_episodes must be a positive integer, got {n_episodes!r}")
    scenario = scenario_of(env)
    horizon = max_steps or getattr(env, "max_steps", None) or env.base_env.max_steps
    local = without_state(env)
    rounds = math.ceil(n_episodes / env.batch_size[0])
    rollouts: list[TensorDictBase] = []
    mode = ExplorationType.DETERMINISTIC if deterministic else ExplorationType.RANDOM
    with torch.no_grad(), set_exploration_type(mode):
        for k in range(rounds):
            torch.manual_seed(seed + k)  # the policy's own samples, when it samples
            local.set_seed(seed + k)
            rollouts.append(local.rollout(horizon, policy=policy, break_when_any_done=False))
    episodes = torch.cat(rollouts, 0)[:n_episodes]
    return summarize(episodes, dt=scenario.cfg.dt)
