"""Shared helpers: small worlds built straight from VMAS, so tests can script every step."""

from __future__ import annotations

import torch
from tensordict import TensorDict

import mingle


def make_world(num_envs: int = 1, seed: int = 0, **options):
    """A raw VMAS environment of the Mingle world and its scenario (``mingle.make_world``)."""
    return mingle.make_world(num_envs=num_envs, seed=seed, **options)


def drive(env, v: float, w: float, steps: int):
    """Send every robot the same (v m/s, w rad/s) for ``steps`` steps; returns the last step's output."""
    action = torch.tensor([[v, w]]).expand(env.num_envs, 2)
    out = None
    for _ in range(steps):
        out = env.step([action.clone() for _ in env.agents])
    return out


def hand_rollout() -> TensorDict:
    """A rollout [2 envs, 4 steps] of 2 robots with hand-counted metrics.

    Env 0: robot 0 touches robot 1 at steps 0 and 2-3 (two onsets), robot 0 arrives at step
    1 and robot 1 at step 3 (success at step 3), rewards 1 and 2 per step. Env 1: no contact,
    nobody arrives, robot 0 idles for steps 0-2 (0.3 s).
    """
    b, t, n = 2, 4, 2

    def series(values):
        return torch.tensor(values, dtype=torch.float32).view(b, t, n, 1)

    zeros = series([[[0, 0]] * t] * b)
    info = {k: zeros.clone() for k in ("collision_wall", "collision_obstacle", "idle", "blocked", "on_goal")}
    info["collision_agent"] = series([[[1, 1], [0, 0], [1, 1], [1, 1]], [[0, 0]] * t])
    info["arrived"] = series([[[0, 0], [1, 0], [1, 0], [1, 1]], [[0, 0]] * t])
    info["time_to_goal"] = series([[[0.1, 0.1], [0.2, 0.2], [0.2, 0.3], [0.2, 0.4]], [[0.1, 0.1]] * t])
    info["success"] = series([[[0, 0], [0, 0], [0, 0], [1, 1]], [[0, 0]] * t])
    info["idle"] = series([[[0, 0]] * t, [[1, 0], [1, 0], [1, 0], [0, 0]]])
    reward = series([[[1, 2]] * t, [[0, 0]] * t])
    return TensorDict(
        {"next": {"agents": {"info": info, "reward": reward}, "done": torch.zeros(b, t, 1, dtype=torch.bool)}},
        batch_size=[b, t],
    )
