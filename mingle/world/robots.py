"""TurtleBot3 models: the physical limits the simulated robots obey.

Figures are from the ROBOTIS TurtleBot3 e-Manual (hardware specifications) and the
``turtlebot3_navigation2`` parameter files (``robot_radius``).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class RobotSpec:
    """A differential-drive robot: body radius (m), top speed (m/s), top turn rate (rad/s)."""

    name: str
    radius: float
    max_linear: float
    max_angular: float


ROBOTS: dict[str, RobotSpec] = {
    # Burger: 138 x 178 mm footprint; nav2 uses robot_radius 0.105 m.
    "burger": RobotSpec("burger", radius=0.105, max_linear=0.22, max_angular=2.84),
    # Waffle Pi: 281 x 306 mm footprint; nav2 uses robot_radius 0.22 m.
    "waffle_pi": RobotSpec("waffle_pi", radius=0.22, max_linear=0.26, max_angular=1.82),
}


def robot_spec(name: str) -> RobotSpec:
    """The :class:`RobotSpec` called ``name`` (``"burger"`` or ``"waffle_pi"``)."""
    if name not in ROBOTS:
        raise ValueError(f"robot must be one of {sorted(ROBOTS)}, got {name!r}")
    return ROBOTS[name]
