"""Shared helpers: small worlds built straight from VMAS, so tests can script every step."""

from __future__ import annotations

import torch
import vmas

from mingle import MingleScenario


def make_world(num_envs: int = 1, seed: int = 0, **options):
    """A raw VMAS environment of the Mingle world and its scenario."""
    options.setdefault("layout", "open")
    options.setdefault("n_agents", 1)
    env = vmas.make_env(
        scenario=MingleScenario(), num_envs=num_envs, device="cpu", continuous_actions=True, seed=seed, **options
    )
    env.reset()
    return env, env.scenario


def drive(env, v: float, w: float, steps: int):
    """Send every robot the same (v m/s, w rad/s) for ``steps`` steps; returns the last step's output."""
    action = torch.tensor([[v, w]]).expand(env.num_envs, 2)
    out = None
    for _ in range(steps):
        out = env.step([action.clone() for _ in env.agents])
    return out
