"""A LiDAR safety filter: a control-barrier-style limit on each robot's forward speed.

A differential-drive robot only moves along its heading, so it can only run into what
lies in the corridor its body sweeps ahead (or behind). From the robot's own scan the
filter finds the free distance ``h`` in that corridor, beyond a ``margin``, and caps the
speed so that ``dh/dt >= -gain * h``: far from everything the cap exceeds the robot's top
speed; approaching an obstacle it falls linearly to zero at the margin. Turning is never
limited (a round robot cannot hit anything by turning on the spot).
"""

from __future__ import annotations

import torch
from torch import Tensor


def free_distance(ranges: Tensor, angles: Tensor, radius: float, lateral_margin: float) -> tuple[Tensor, Tensor]:
    """Free travel (m) ahead of and behind each robot's body, from ranges [..., K] at beam
    angles [K] (rad, robot frame); beams outside the swept corridor are ignored."""
    x, y = ranges * angles.cos(), ranges * angles.sin()
    corridor = y.abs() < radius + lateral_margin
    inf = torch.full_like(x, float("inf"))
    ahead = torch.where(corridor & (x > 0), x, inf).amin(-1) - radius
    behind = torch.where(corridor & (x < 0), -x, inf).amin(-1) - radius
    return ahead, behind


def limit_speed(v: Tensor, ahead: Tensor, behind: Tensor, margin: float, gain: float) -> Tensor:
    """Commanded forward speeds ``v`` (m/s) clipped to ``[-gain * h_behind, gain * h_ahead]``
    with ``h = max(free - margin, 0)``."""
    top = gain * (ahead - margin).clamp_min(0.0)
    bottom = -gain * (behind - margin).clamp_min(0.0)
    return torch.maximum(torch.minimum(v, top), bottom)
