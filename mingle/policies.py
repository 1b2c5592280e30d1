"""Scripted policies: baselines that need no training.

They read only each robot's own observation, exactly as a trained actor would, so they
run anywhere a policy can (``env.rollout(policy=...)``, :func:`mingle.render_rollout`).
"""

from __future__ import annotations

import torch
from tensordict.nn import TensorDictModule
from torch import Tensor, nn

from .env import scenario_of


class _GoToGoal(nn.Module):
    def __init__(self, layout: dict[str, slice], v_max: float, w_max: float, n_rays: int, caution: float) -> None:
        super().__init__()
        self.layout, self.v_max, self.w_max, self.caution = layout, v_max, w_max, caution
        # beams within 30 degrees of straight ahead; the LiDAR's beam 0 points forward
        k = torch.arange(n_rays) * 360.0 / n_rays
        self.register_buffer("front", (k <= 30.0) | (k >= 330.0), persistent=False)

    def forward(self, obs: Tensor) -> Tensor:
        dist = obs[..., self.layout["goal_distance"]].squeeze(-1)
        cos_b, sin_b = obs[..., self.layout["goal_bearing_cos_sin"]].unbind(-1)
        bearing = torch.atan2(sin_b, cos_b)
        ahead = obs[..., self.layout["lidar"]][..., self.front].amin(-1)
        # drive when roughly facing the goal, slow near it, and slow when something is close ahead
        v = self.v_max * cos_b.clamp(min=0.0) ** 2 * (dist / 0.3).clamp(max=1.0)
        v = v * ((ahead - 0.15) / self.caution).clamp(0.0, 1.0)
        w = (2.0 * bearing).clamp(-self.w_max, self.w_max)
        return torch.stack((v, w), -1)


def go_to_goal(env, caution: float = 0.3) -> TensorDictModule:
    """A proportional go-to-goal controller for every robot of ``env``.

    Turns towards the goal at ``2 * bearing`` rad/s, drives at up to the robot's top speed
    when facing it, and slows linearly when the nearest thing within 30 degrees ahead is
    closer than ``0.15 + caution`` m. It does not plan around walls, so it shows what
    coordination a learned policy must add (it jams in doorways).
    """
    if caution <= 0:
        raise ValueError(f"caution must be positive (m), got {caution}")
    scenario = scenario_of(env)
    module = _GoToGoal(
        scenario.observation_layout(),
        scenario.spec.max_linear,
        scenario.spec.max_angular,
        scenario.lidar.n_rays,
        caution,
    ).to(scenario.dev)
    return TensorDictModule(module, in_keys=[("agents", "observation")], out_keys=[("agents", "action")])
