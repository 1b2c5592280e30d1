"""Every option of the Mingle world, its default, its unit and where the default comes from.

:class:`WorldConfig` is built from the keyword arguments of :func:`mingle.make_env` (or of
``vmas.make_env(scenario=MingleScenario(), ...)``); a misspelt option or a value out of
range raises ``ValueError`` naming the option and what it accepts.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from .layouts import Layout, load_layout
from .robots import RobotSpec, robot_spec
from .sensing import LidarModel

DEFAULT_REWARD_WEIGHTS: dict[str, float] = {
    "progress": 10.0,  # potential-based: gamma * phi(s') - phi(s) with phi = -w * distance (m)
    "distance": 0.1,  # per step and metre from the goal; 0.1 = (1 - gamma) * 10 (see rewards.py)
    "distance_progress": 0.0,  # per metre of approach, w * (d_prev - d): potential-based only for gamma = 1
    "goal": 5.0,  # once, on a robot's first arrival in an episode
    "collision_agent": 1.0,  # per step in contact with another robot
    "collision_wall": 1.0,  # per step in contact with a wall
    "collision_obstacle": 1.0,  # per step in contact with a door, barrier or obstacle
    "time": 0.01,  # per step spent away from the goal
    "proximity": 0.0,  # per step, ramping up as clearance falls below safety_margin
    "overshoot": 0.0,  # per step off the goal after arriving, and per step on it at full speed
    "deadlock": 0.0,  # per step away from the goal with no net progress over the last deadlock_s
    "occupancy": 0.0,  # per step on the goal
    "coordination": 0.0,  # per step, the share of the team not yet arrived (the same for every robot)
    "spacing": 0.0,  # per step, ramping up as the gap to the nearest robot falls below spacing
}


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


_SCALAR_CHECKS = {  # annotation -> (test, what it allows)
    "bool": (lambda x: isinstance(x, bool), "True or False"),
    "int": (lambda x: isinstance(x, int) and not isinstance(x, bool), "an integer"),
    "float": (_is_number, "a finite number"),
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
        team_reward: every robot receives the team's mean reward, so each robot's return
            depends on what its teammates do (a cooperative game with one shared objective;
            the per-term logs stay per robot).
        terminate_on_success: end an episode early once every robot is on its goal (a true
            terminal: ``("next", "terminated")``); otherwise every episode ends at the horizon, a
            time limit, reported as ``("next", "truncated")``.
        max_steps: the horizon in steps of ``dt``; ``None`` takes the layout's (300 for ``doors``).
        gamma: the discount the learner uses, in (0, 1]; the ``progress`` term is potential-based
            for this discount (training passes ``train.gamma``).
        time_in_state: the global state ends with the share of the episode still to run (1 at
            the start, 0 at the horizon), so a critic can tell how much time is left.
        time_in_obs: each robot's observation also ends with that share (off by default: the
            actor then acts on what a robot senses only).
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
        deadlock_s: the window (s) of the ``deadlock`` term: a robot away from its goal that has
            gained less than ``idle_speed * deadlock_s`` metres of net progress over the last
            ``deadlock_s`` seconds is charged, however it moved in between.
        spacing: robot-to-robot gap (m) below which the ``spacing`` term starts to bite.
        idle_report_s: in the metrics, a robot idle (or blocked) for this long in total (s)
            counts in ``idle_agents`` (``blocked_agents``).
        stuck_s: in the metrics, an episode is deadlocked when it ends with a robot away from
            its goal that was idle or blocked for every step of the last ``stuck_s`` seconds.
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
    team_reward: bool = False
    terminate_on_success: bool = False
    max_steps: int | None = None
    gamma: float = 0.99
    time_in_state: bool = True
    time_in_obs: bool = False
    idle_speed: float = 0.02
    idle_turn_rate: float = 0.1
    blocked_distance: float = 0.3
    blocked_sector: float = 30.0
    safety_margin: float = 0.1
    safety_filter: bool = False
    safety_gain: float = 2.0
    deadlock_s: float = 3.0
    idle_report_s: float = 2.0
    stuck_s: float = 3.0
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
        self._check_types()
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
            "idle_report_s",
            "stuck_s",
        )
        for name in positive:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        if isinstance(self.gamma, bool) or not isinstance(self.gamma, (int, float)) or not 0 < self.gamma <= 1:
            raise ValueError(f"gamma must be a number in (0, 1], got {self.gamma!r}")
        if self.max_steps is not None and (
            isinstance(self.max_steps, bool) or not isinstance(self.max_steps, int) or self.max_steps < 1
        ):
            raise ValueError(
                f"max_steps must be None or an integer >= 1 (steps of {self.dt} s), got {self.max_steps!r}"
            )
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

    def _check_types(self) -> None:
        """Each plain ``bool``, ``int`` and ``float`` option (``| None`` too) has that type:
        a finite number for a float, a whole number for an int, True or False for a bool."""
        for f in fields(self):
            kind, optional = f.type.removesuffix(" | None"), f.type.endswith(" | None")
            value = getattr(self, f.name)
            if (optional and value is None) or kind not in _SCALAR_CHECKS:
                continue
            ok, allowed = _SCALAR_CHECKS[kind]
            if not ok(value):
                allowed += " or None" if optional else ""
                raise ValueError(f"{f.name} must be {allowed}, got {value!r} ({type(value).__name__})")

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
    def horizon(self) -> int:
        """Episode length in steps: ``max_steps``, or the layout's own."""
        return self.max_steps if self.max_steps is not None else self.layout_data.max_steps

    @property
    def deadlock_steps(self) -> int:
        """The ``deadlock`` window in steps (at least 1)."""
        return max(1, round(self.deadlock_s / self.dt))

    @property
    def weights(self) -> dict[str, float]:
        extra = {k: 1.0 for k in self.reward_terms}
        return {**DEFAULT_REWARD_WEIGHTS, **extra, **{k: float(v) for k, v in self.reward.items()}}
