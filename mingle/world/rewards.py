"""The reward as a sum of named, weighted terms.

Each term maps a :class:`~mingle.world.metrics.StepView` to a [B, N] tensor; the world
multiplies it by its weight (``WorldConfig.reward``), sums the terms into each robot's
reward and logs every weighted term in the info as ``reward_<name>``.

================================  ==================================================  =========
term                              formula (per robot, per step)                       default w
================================  ==================================================  =========
``progress`` (potential-based)    ``w * (d_prev - d)``, d = distance to goal (m)      10
``goal``                          ``w`` on the first arrival of the episode             5
``collision_agent``               ``-w`` while touching another robot                    1
``collision_wall``                ``-w`` while touching a wall                           1
``collision_obstacle``            ``-w`` while touching a door/barrier/obstacle          1
``time``                          ``-w`` while away from the goal                        0.01
``proximity``                     ``-w * clip(1 - c / m, 0, 1)``, c = clearance to      0
                                  the nearest thing (m), m = ``safety_margin``
``overshoot``                     ``-w * (1[left the goal after arriving]``             0
                                  ``+ 1[on goal] * |v| / v_max)``, v = speed (m/s)
``deadlock``                      ``-w`` while away from the goal with no progress      0
                                  for ``deadlock_s`` (s) or more
``occupancy``                     ``+w`` while on the goal                              0
``coordination``                  ``-w * 1[not arrived] * a``, a = share of the other    0
                                  robots that have arrived
``spacing``                       ``-w * clip(1 - g / s, 0, 1)``, g = gap to the         0
                                  nearest robot (m), s = ``spacing``
================================  ==================================================  =========

``progress`` is potential-based shaping with potential ``-w d``: summed over an episode
it telescopes to ``w (d_0 - d_T)``, so it cannot be farmed by going back and forth, and
shaping of the form ``gamma * phi(s') - phi(s)`` leaves the optimal policy unchanged (Ng,
Harada and Russell, 1999). The other terms change what is optimal, on purpose: ``time``
asks for speed, ``overshoot`` for a gentle arrival, ``coordination`` for arrivals close
together. Shaping that is not potential-based can be farmed: paying only for approach,
``max(0, d_prev - d)``, pays a robot to drive back and forth, as chapter 5 shows.

A user-written term is any function of the view returning [B, N], passed by name
(``make_env(reward_terms={"mine": fn}, reward={"mine": 0.5})``) or, from a config, as an
import path ``"package.module:function"``; its weight defaults to 1.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping

import torch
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


def overshoot(v: StepView) -> Tensor:
    left = v.arrived & ~v.on_goal
    fast = v.on_goal.float() * (v.speed.abs() / v.max_speed).clamp(0.0, 1.0)
    return -(left.float() + fast)


def deadlock(v: StepView) -> Tensor:
    return -(~v.on_goal & (v.stalled_s >= v.deadlock_s)).float()


def occupancy(v: StepView) -> Tensor:
    return v.on_goal.float()


def coordination(v: StepView) -> Tensor:
    n = v.arrived.shape[-1]
    if n < 2:
        return torch.zeros_like(v.dist)
    others = (v.arrived.sum(-1, keepdim=True) - v.arrived.float()) / (n - 1)
    return -(~v.arrived).float() * others


def spacing(v: StepView) -> Tensor:
    return -(1.0 - v.neighbour_gap / v.spacing).clamp(0.0, 1.0)


TERMS: dict[str, RewardTerm] = {
    "progress": progress,
    "goal": goal,
    "collision_agent": collision_agent,
    "collision_wall": collision_wall,
    "collision_obstacle": collision_obstacle,
    "time": time,
    "proximity": proximity,
    "overshoot": overshoot,
    "deadlock": deadlock,
    "occupancy": occupancy,
    "coordination": coordination,
    "spacing": spacing,
}
POTENTIAL_BASED = frozenset({"progress"})


def resolve_terms(terms: Mapping[str, RewardTerm | str]) -> dict[str, RewardTerm]:
    """User-written terms by name: callables as given, ``"module:function"`` imported."""
    out = {}
    for name, term in terms.items():
        if name in TERMS:
            raise ValueError(f"reward_terms: {name!r} is a built-in term; give yours another name")
        if isinstance(term, str):
            module, _, attr = term.partition(":")
            try:
                term = getattr(importlib.import_module(module), attr)
            except (ImportError, AttributeError, ValueError) as err:
                raise ValueError(f"reward_terms[{name!r}]: cannot import {term!r} ('package.module:function')") from err
        if not callable(term):
            raise ValueError(f"reward_terms[{name!r}] must be a function of the StepView, got {term!r}")
        out[name] = term
    return out


def weighted_terms(
    view: StepView, weights: Mapping[str, float], extra: Mapping[str, RewardTerm] | None = None
) -> dict[str, Tensor]:
    """Each term times its weight, [B, N]; terms with weight 0 still appear (as zeros).
    ``extra`` terms (see :func:`resolve_terms`) weigh ``weights.get(name, 1.0)``."""
    zeros = torch.zeros_like(view.dist)  # switched-off terms are logged, not computed
    out = {name: weights[name] * TERMS[name](view) if weights[name] else zeros for name in TERMS}
    for name, term in (extra or {}).items():
        value = term(view)
        if value.shape != view.dist.shape:
            raise ValueError(
                f"reward term {name!r} must return shape {tuple(view.dist.shape)}, got {tuple(value.shape)}"
            )
        out[name] = weights.get(name, 1.0) * value.float()
    return out
