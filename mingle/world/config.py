"""Every option of the Mingle world, its default, its unit and where the default comes from.

:class:`WorldConfig` is built from the keyword arguments of :func:`mingle.make_env` (or of
``vmas.make_env(scenario=MingleScenario(), ...)``); a misspelt option or a value out of
range raises ``ValueError`` naming the option and what it accepts.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from .layouts import Layout, load_layout
from .robots import RobotSpec, robot_spec
from .sensing import LidarModel

DEFAULT_REWARD_WEIGHTS: dict[str, float] = {
    "progress": 10.0,  # per metre of approach to the goal (potential-based)
    "goal": 5.0,  # once, on a robot's first arrival in an episode
    "collision_agent": 1.0,  # per step in contact with another robot
    "collision_wall": 1.0,  # per step in contact with a wall
    "collision_obstacle": 1.0,  # per step in contact with a door, barrier or obstacle
    "time": 0.01,  # per step spent away from the goal
    "proximity": 0.0,  # per step, ramping up as clearance falls below safety_margin
    "overshoot": 0.0,  # per step off the goal after arriving, and per step on it at full speed
    "deadlock": 0.0,  # per step stalled away from the goal for deadlock_s or longer
    "occupancy": 0.0,  # per step on the goal
    "coordination": 0.0,  # per step not yet arrived, times the share of teammates that have
    "spacing": 0.0,  # per step, ramping up as the gap to the nearest robot falls below spacing
}


@dataclass(frozen=True)
class WorldConfig:
    """Options of the Mingle world (metres, seconds, radians unless stated).

    Attributes:
        layout: a layout name (see :func:`mingle.list_layouts`), dict or :class:`Layout`.
        n_agents: robots in the team, at least 1 and at most what the spawn regions hold.
        robot: ``"burger"`` (default) or ``"waffle_pi"``; sets radius and speed limits.
        dt: control period, 0.1 s (10 Hz, the rate of TurtleBot3's ``cmd_vel`` loop). The LiDAR
            is read every step, twice the LDS-01's 5 Hz, a simplification.
        n_rays: LiDAR beams kept from the LDS-01's 360 (24: one every 15 degrees).
        lidar_noise_std: Gaussian range noise (m); Gazebo's TurtleBot3 model uses 0.01.
        lidar_dropout: probability that a beam returns nothing (reads max range).
        lidar_occluded: sectors (start, end) in degrees, robot frame, that read max range.
        goal_radius: a robot is on its goal when its centre is this close (0.1 m).
        neighbour_range: the nearest other robot is observed within this range (3.5 m, the
            LiDAR's reach).
        door_beacon: each robot also observes its nearest door (position, open flag, time to
            the next switch), as a door with a status light would show it.
        door_hold: a door due to close stays open while a robot stands in its doorway, as
            automatic doors with a presence sensor do.
        door_period: overrides every door's period range (s), e.g. ``(4.0, 6.0)``.
        door_open_fraction: overrides every door's open share of its period (0-1).
        n_obstacles: overrides the layout's number of round obstacles.
        goal_spacing: centre-to-centre spacing (m) of the places goals are drawn from; the
            default, ``2 * radius + 0.1``, packs goals as tightly as robots fit. Wider spacing
            keeps robots apart as they arrive, fewer places keep fewer goals to choose from.
        terminate_on_success: end an episode early once every robot is on its goal.
        idle_speed: below this speed (m/s) and ``idle_turn_rate`` (rad/s) a robot away from
            its goal counts as idle.
        blocked_distance: a robot is blocked when something is this close (m, from its centre)
            within ``blocked_sector`` degrees either side of its heading and it makes less
            than ``idle_speed`` of progress towards its goal.
        safety_margin: clearance (m) below which the ``proximity`` reward term starts to bite,
            and that the safety filter keeps free.
        safety_filter: cap each robot's forward speed from its own LiDAR scan so that it stops
            ``safety_margin`` short of what lies ahead (see :mod:`mingle.world.safety`).
        safety_gain: how fast (1/s) the filter lets a robot close the free distance.
        deadlock_s: stall time (s) away from the goal after which the ``deadlock`` term bites.
        spacing: robot-to-robot gap (m) below which the ``spacing`` term starts to bite.
        reward: weights of the reward terms; missing terms keep their defaults.
        reward_terms: user-written terms, name -> function of the
            :class:`~mingle.world.metrics.StepView` (or ``"module:function"``); weight 1 unless
            ``reward`` names them.
    """

    layout: str | Mapping[str, Any] | Layout = "doors"
    n_agents: int = 4
    robot: str = "burger"
    dt: float = 0.1
    n_rays: int = 24
    lidar_noise_std: float = 0.0
    lidar_dropout: float = 0.0
    lidar_occluded: tuple[tuple[float, float], ...] = ()
    goal_radius: float = 0.1
    neighbour_range: float = 3.5
    door_beacon: bool = True
    door_hold: bool = True
    door_period: tuple[float, float] | None = None
    door_open_fraction: float | None = None
    n_obstacles: int | None = None
    goal_spacing: float | None = None
    terminate_on_success: bool = False
    idle_speed: float = 0.02
    idle_turn_rate: float = 0.1
    blocked_distance: float = 0.3
    blocked_sector: float = 30.0
    safety_margin: float = 0.1
    safety_filter: bool = False
    safety_gain: float = 2.0
    deadlock_s: float = 3.0
    spacing: float = 0.3
    reward: Mapping[str, float] = field(default_factory=dict)
    reward_terms: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def from_kwargs(cls, kwargs: Mapping[str, Any]) -> WorldConfig:
        """Build from keyword arguments, rejecting unknown ones by name."""
        allowed = {f.name for f in fields(cls)}
        unknown = sorted(set(kwargs) - allowed)
        if unknown:
            raise ValueError(f"unknown world option(s) {unknown}; allowed: {sorted(allowed)}")
        return cls(**kwargs)

    def __post_init__(self) -> None:
        positive = (
            "dt",
            "safety_margin",
            "goal_radius",
            "neighbour_range",
            "idle_speed",
            "idle_turn_rate",
            "blocked_distance",
            "deadlock_s",
            "spacing",
        )
        for name in positive:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or value <= 0:
                raise ValueError(f"{name} must be a positive number, got {value!r}")
        if not 0 < self.blocked_sector <= 180:
            raise ValueError(f"blocked_sector must be in (0, 180] degrees, got {self.blocked_sector}")
        if not isinstance(self.n_agents, int) or self.n_agents < 1:
            raise ValueError(f"n_agents must be an integer >= 1, got {self.n_agents!r}")
        if self.n_obstacles is not None and (not isinstance(self.n_obstacles, int) or self.n_obstacles < 0):
            raise ValueError(f"n_obstacles must be an integer >= 0, got {self.n_obstacles!r}")
        if self.goal_spacing is not None and (
            not isinstance(self.goal_spacing, (int, float)) or self.goal_spacing < 2 * self.spec.radius
        ):
            diameter = 2 * self.spec.radius
            raise ValueError(
                f"goal_spacing must be a number >= the robot's diameter {diameter} m, got {self.goal_spacing!r}"
            )
        if self.door_open_fraction is not None and not 0 <= self.door_open_fraction <= 1:
            raise ValueError(f"door_open_fraction must be in [0, 1], got {self.door_open_fraction}")
        if self.door_period is not None:
            lo, hi = self.door_period
            if not 0 < lo <= hi:
                raise ValueError(f"door_period must be (low, high) with 0 < low <= high (s), got {self.door_period}")
        known = set(DEFAULT_REWARD_WEIGHTS) | set(self.reward_terms)
        unknown = sorted(set(self.reward) - known)
        if unknown:
            raise ValueError(f"unknown reward term(s) {unknown}; allowed: {sorted(known)}")
        robot_spec(self.robot)  # raises for an unknown robot
        self.lidar  # noqa: B018  (validates the LiDAR options)
        load_layout(self.layout)

    @property
    def spec(self) -> RobotSpec:
        return robot_spec(self.robot)

    @property
    def lidar(self) -> LidarModel:
        return LidarModel(
            n_rays=self.n_rays,
            noise_std=self.lidar_noise_std,
            dropout=self.lidar_dropout,
            occluded=tuple(tuple(s) for s in self.lidar_occluded),
        )

    @property
    def layout_data(self) -> Layout:
        return load_layout(self.layout)

    @property
    def weights(self) -> dict[str, float]:
        extra = {k: 1.0 for k in self.reward_terms}
        return {**DEFAULT_REWARD_WEIGHTS, **extra, **{k: float(v) for k, v in self.reward.items()}}
