"""Chapter 3 exercises: a robot's view of its goal, and unicycle kinematics."""

from __future__ import annotations

import math

import torch
from torch import Tensor

from .core import Case, Exercise, register


def goal_bearing(pos: Tensor, heading: Tensor | float, goal: Tensor) -> tuple[Tensor, Tensor]:
    """Distance (m) and bearing (rad, counter-clockwise from the heading, in (-pi, pi]) of ``goal`` seen
    from a robot at ``pos`` [..., 2] facing ``heading`` [...] (rad)."""
    heading = torch.as_tensor(heading, dtype=pos.dtype)
    d = goal - pos
    c, s = heading.cos(), heading.sin()
    x, y = c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]
    return torch.linalg.vector_norm(d, dim=-1), torch.atan2(y, x)


def unicycle_step(pose: Tensor, v: float, w: float, dt: float) -> Tensor:
    """Pose [x, y, theta] after driving at ``v`` (m/s) and turning at ``w`` (rad/s) for ``dt`` s,
    integrated exactly (a straight line when ``w`` is 0, an arc of radius v / w otherwise)."""
    x, y, th = (float(p) for p in pose)
    if abs(w) < 1e-9:
        return torch.tensor([x + v * math.cos(th) * dt, y + v * math.sin(th) * dt, th])
    r, th1 = v / w, th + w * dt
    return torch.tensor([x + r * (math.sin(th1) - math.sin(th)), y - r * (math.cos(th1) - math.cos(th)), th1])


register(
    Exercise(
        "goal_bearing",
        goal_bearing,
        (
            Case((torch.tensor([0.0, 0.0]), 0.0, torch.tensor([1.0, 0.0])), "goal straight ahead"),
            Case((torch.tensor([0.0, 0.0]), torch.pi / 2, torch.tensor([1.0, 0.0])), "goal to the right"),
            Case((torch.tensor([1.0, 1.0]), torch.pi, torch.tensor([-1.0, 2.0])), "goal behind and to the right"),
            Case(
                (
                    torch.tensor([[0.0, 0.0], [2.0, -1.0]]),
                    torch.tensor([0.3, -2.0]),
                    torch.tensor([[1.0, 1.0], [0.0, 0.0]]),
                ),
                "a batch",  # no goal at a robot's own position: its bearing would be undefined
            ),
        ),
        where="the frame the bearing is measured in: the robot's, which turns with its heading",
        hint="rotate the world-frame offset goal - pos by -heading, then take its length and atan2",
    )
)
register(
    Exercise(
        "unicycle_step",
        unicycle_step,
        (
            Case((torch.tensor([0.0, 0.0, 0.0]), 0.2, 0.0, 1.0), "straight ahead for 1 s"),
            Case((torch.tensor([1.0, 2.0, math.pi / 2]), 0.1, 0.0, 2.0), "facing +y for 2 s"),
            Case((torch.tensor([0.0, 0.0, 0.0]), 0.0, 1.5, 1.0), "turning in place"),
            Case((torch.tensor([0.5, -0.5, 0.3]), 0.2, 0.5, 2.0), "2 s on an arc"),
        ),
        atol=1e-3,
        where="the path while turning: an arc, not a straight step followed by a turn",
        hint="on an arc of radius r = v / w: x += r (sin th1 - sin th0), y -= r (cos th1 - cos th0)",
    )
)
