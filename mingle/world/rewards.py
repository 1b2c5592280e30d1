"""The reward as a sum of named, weighted terms.

Each term maps a :class:`~mingle.world.metrics.StepView` to a [B, N] tensor; the world
multiplies it by its weight (``WorldConfig.reward``), sums the terms into each robot's
reward and logs every weighted term in the info as ``reward_<name>``.

============================  =============================================  =========
term                          formula (per robot, per step)                  default w
============================  =============================================  =========
``progress`` (potential)      ``w * (d_prev - d)``, d = distance to goal (m)  10
``goal``                      ``w`` on the first arrival of the episode        5
``collision_agent``           ``-w`` while touching another robot               1
``collision_wall``            ``-w`` while touching a wall                      1
``collision_obstacle``        ``-w`` while touching a door/barrier/obstacle     1
``time``                      ``-w`` while away from the goal                   0.01
``proximity``                 ``-w * clip(1 - c / m, 0, 1)``, c = clearance    0
                              to the nearest thing (m), m = safety margin
============================  =============================================  =========

``progress`` is potential-based shaping with potential ``-w d``: summed over an episode
it telescopes to ``w (d_0 - d_T)``, so it cannot be farmed by going back and forth.
``proximity`` ramps from 0 at ``safety_margin`` (0.1 m) of clearance to ``-w`` at contact:
it warns before a contact happens, which a per-contact penalty cannot.
"""

from __future__ import annotations

from collections.abc import Callable

from torch import Tensor

from .metrics import StepView

RewardTerm = Callable[[StepView], Tensor]


def progress(v: StepView) -> Tensor:
    return v.prev_dist - v.dist


def goal(v: StepView) -> Tensor:
    return v.newly_arrived.float()


def collision_agent(v: StepView) -> Tensor:
    return -v.contact_agent.float()


def collision_wall(v: StepView) -> Tensor:
    return -v.contact_wall.float()


def collision_obstacle(v: StepView) -> Tensor:
    return -v.contact_obstacle.float()


def time(v: StepView) -> Tensor:
    return -(~v.on_goal).float()


def proximity(v: StepView) -> Tensor:
    return -(1.0 - v.clearance / v.safety_margin).clamp(0.0, 1.0)


TERMS: dict[str, RewardTerm] = {
    "progress": progress,
    "goal": goal,
    "collision_agent": collision_agent,
    "collision_wall": collision_wall,
    "collision_obstacle": collision_obstacle,
    "time": time,
    "proximity": proximity,
}
POTENTIAL_BASED = frozenset({"progress"})


def weighted_terms(view: StepView, weights: dict[str, float]) -> dict[str, Tensor]:
    """Each term times its weight, [B, N]; terms with weight 0 still appear (as zeros)."""
    return {name: weights[name] * TERMS[name](view) for name in TERMS}
