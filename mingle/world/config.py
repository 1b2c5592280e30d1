"""Every option of the Mingle world, its default, its unit, where the default comes from and
what it allows.

:class:`WorldConfig` is built from the keyword arguments of :func:`mingle.make_env` (or of
``vmas.make_env(scenario=MingleScenario(), ...)``); a misspelt option or a value out of
range raises ``ValueError`` naming the option, the value and what it accepts.

What an option allows is declared once, as a :class:`Rule` in its field's metadata
(``fields(WorldConfig)[i].metadata["rule"]``): the checks read it, and so do the tests that
feed every option values inside and outside its range. A range that depends on other
options (how many robots a layout holds) is a rule's ``derive``, called with the config.

>>> WorldConfig(door_period=(1.0, float("inf")))
Traceback (most recent call last):
...
ValueError: door_period must be a pair (low, high) of finite numbers > 0.0 with low <= high (s) or None, got (1.0, inf)
"""

from __future__ import annotations

import inspect
import math
import re
from collections.abc import Callable, Mapping
from dataclasses import MISSING, dataclass, field, fields, replace
from functools import cached_property
from typing import Any

import torch

from .geometry import CLEARANCE, grid_places
from .layouts import Layout, Rect, load_layout
from .rewards import DEFAULT_REWARD_WEIGHTS, check_terms  # each term's default weight, declared with the term
from .robots import ROBOTS, RobotSpec, robot_spec
from .sensing import LDS01_BEAMS, LidarModel

SEED_MAX = 2**32 - 1  # numpy's seeds, which VMAS also sets, are 32-bit
STEPS_MAX = 10**7  # a horizon (steps) beyond any episode the kit runs; int64 counters stay far away
NUM_ENVS_MAX = 10**6  # environments side by side: more would not fit in memory with any team


def _is_number(x: Any) -> bool:
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _is_int(x: Any) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


@dataclass(frozen=True)
class Rule:
    """What an option allows: ``ok(value)`` says whether ``value`` is allowed, ``allowed`` says it in words.

    The rest declares the range for whoever generates values (the tests): ``kind`` (``"int"``,
    ``"float"``, ``"bool"``, ``"choice"``, or a composite: ``"pair"``, ``"sectors"``,
    ``"weights"``, ``"terms"``, ``"layout"``, ``"device"``), the bounds ``low``/``high``
    (``low_open``/``high_open``: excluded), ``optional`` (None allowed), ``choices``, ``item``
    (the rule of each number inside a composite) and ``derive``: for a range that depends on
    other options, ``derive(config)`` is the rule that applies there.
    """

    allowed: str
    ok: Callable[[Any], bool]
    kind: str = "other"
    low: float = -math.inf
    high: float = math.inf
    low_open: bool = False
    high_open: bool = False
    optional: bool = False
    choices: tuple = ()
    item: Rule | None = None
    derive: Callable[[Any], Rule] | None = None


def count(minimum: int = 1, maximum: int | None = None, words: str | None = None) -> Rule:
    """A whole number from ``minimum`` to ``maximum`` (included; None: no limit)."""
    if words is None and maximum is not None:
        words = {1: f"a positive integer <= {maximum}", 0: f"an integer >= 0 and <= {maximum}"}.get(
            minimum, f"an integer in [{minimum}, {maximum}]"
        )
    elif words is None:
        words = "a positive integer" if minimum == 1 else f"an integer >= {minimum}"
    high = math.inf if maximum is None else maximum
    return Rule(words, lambda x: _is_int(x) and minimum <= x <= high, "int", minimum, high)


def number(
    low: float = -math.inf,
    high: float = math.inf,
    low_open: bool = False,
    high_open: bool = False,
    words: str | None = None,
) -> Rule:
    """A finite number from ``low`` (excluded with ``low_open``) to ``high`` (excluded with ``high_open``)."""
    if words is not None:
        pass
    elif math.isinf(low) and math.isinf(high):
        words = "a finite number"
    elif math.isinf(high):
        words = f"a finite number {'>' if low_open else '>='} {float(low)}"
    else:
        words = f"in {'(' if low_open else '['}{float(low)}, {float(high)}{')' if high_open else ']'}"

    def ok(x: Any) -> bool:
        if not _is_number(x):
            return False
        above = low < x if low_open else low <= x
        return above and (x < high if high_open else x <= high)

    return Rule(words, ok, "float", low, high, low_open, high_open)


def one_of(*options: Any) -> Rule:
    """One of ``options``."""
    return Rule(
        f"one of {', '.join(map(repr, options))}",
        lambda x: isinstance(x, type(options[0])) and x in options,
        "choice",
        choices=options,
    )


def optional(rule: Rule, words: str = "null") -> Rule:
    """``rule`` or None (``words``: how None is written, ``null`` in YAML, ``None`` in Python)."""
    derive = None if rule.derive is None else (lambda cfg: optional(rule.derive(cfg), words))
    return replace(
        rule, allowed=f"{rule.allowed} or {words}", ok=lambda x: x is None or rule.ok(x), optional=True, derive=derive
    )


def derived(rule: Rule, derive: Callable[[Any], Rule]) -> Rule:
    """``rule``, narrowed where it applies by ``derive(config)`` (a range that depends on other options)."""
    return replace(rule, derive=derive)


FLAG = Rule("True or False", lambda x: isinstance(x, bool), "bool")
POSITIVE = number(0, low_open=True, words="a positive finite number")
FINITE = number()
SEED = count(0, SEED_MAX)


def available_devices() -> list[str]:
    """The torch devices this machine has: ``cpu``, then ``cuda`` and ``cuda:<i>`` if any, then ``mps``."""
    out = ["cpu"]
    if torch.cuda.is_available():
        out += ["cuda", *(f"cuda:{i}" for i in range(torch.cuda.device_count()))]
    mps = getattr(torch.backends, "mps", None)
    if mps is not None and mps.is_available():
        out += ["mps"]
    return out


def _device_ok(x: Any) -> bool:
    if not isinstance(x, (str, torch.device)):
        return False
    try:
        dev = torch.device(x)
    except (RuntimeError, TypeError, ValueError):
        return False
    return str(dev) in available_devices()


DEVICE = Rule("a torch device available here", _device_ok, "device")


def device_error(device: Any, name: str = "device") -> str | None:
    """The message for a ``device`` this machine cannot run on (named ``name``), else None."""
    if DEVICE.ok(device):
        return None
    return f"{name} must be a torch device available here ({', '.join(available_devices())}), got {device!r}"


def _pair_ok(x: Any) -> bool:
    return isinstance(x, (tuple, list)) and len(x) == 2 and all(POSITIVE.ok(v) for v in x) and x[0] <= x[1]


def _sectors_ok(x: Any) -> bool:
    return isinstance(x, (tuple, list)) and all(
        isinstance(s, (tuple, list)) and len(s) == 2 and all(FINITE.ok(v) for v in s) for s in x
    )


def _weights_ok(x: Any) -> bool:
    return isinstance(x, Mapping) and all(isinstance(k, str) and FINITE.ok(v) for k, v in x.items())


def _terms_ok(x: Any) -> bool:  # each term is checked, and tried, by rewards.check_terms
    return isinstance(x, Mapping) and all(isinstance(k, str) for k in x)


START_DISTANCE = optional(
    replace(
        POSITIVE,
        allowed="a pair (low, high) of distances > 0.0 m with low <= high (m)",
        ok=_pair_ok,
        kind="pair",
        item=POSITIVE,
    ),
    "None",
)
LAYOUT = Rule(  # a name is looked up, and a dict checked, by load_layout, whose messages list the names
    "a layout name (mingle.list_layouts()) or a layout dict",
    lambda x: isinstance(x, (str, Mapping, Layout)),
    "layout",
)
DOOR_PERIOD = optional(
    replace(
        POSITIVE,
        allowed="a pair (low, high) of finite numbers > 0.0 with low <= high (s)",
        ok=_pair_ok,
        kind="pair",
        item=POSITIVE,
    ),
    "None",
)
SECTORS = Rule("a list of (start, end) pairs of finite numbers (degrees)", _sectors_ok, "sectors", item=FINITE)
WEIGHTS = Rule("a mapping of reward term -> finite number", _weights_ok, "weights", item=FINITE)
TERMS = Rule("a mapping of name -> function of the StepView or 'module:function'", _terms_ok, "terms")


def _rule(rule: Rule, default: Any, *, listed: bool = False, stage: bool = False) -> Any:
    """A field whose value must pass ``rule``. ``listed``: the experiment's ``env`` part sets it
    (``configs/env/mingle.yaml``; the others are added with ``+env.<option>``); ``stage``: a
    curriculum stage may change it."""
    metadata = {"rule": rule, "listed": listed, "stage": stage}
    if default is dict:
        return field(default_factory=dict, metadata=metadata)
    return field(default=default, metadata=metadata)


def listed_options() -> list[str]:
    """The world options the experiment's ``env`` part sets (the rest: ``+env.<option>``)."""
    return [f.name for f in fields(WorldConfig) if f.metadata.get("listed")]


def stage_options() -> frozenset[str]:
    """The world options a curriculum stage may change."""
    return frozenset(f.name for f in fields(WorldConfig) if f.metadata.get("stage"))


def _agents_rule(cfg: WorldConfig) -> Rule:
    most = cfg.max_agents
    return count(1, most, words=f"an integer in [1, {most}] (what layout {cfg.layout_data.name!r} holds)")


def _obstacles_rule(cfg: WorldConfig) -> Rule:
    most = cfg.max_obstacles
    return optional(count(0, most, words=f"at most {most} for layout {cfg.layout_data.name!r}"), "None")


def _spacing_rule(cfg: WorldConfig) -> Rule:
    low, high = 2 * cfg.spec.radius, cfg.max_goal_spacing
    where = f"layout {cfg.layout_data.name!r} can hold n_agents={cfg.n_agents} goals"
    rule = number(
        low, high, words=f"a number in [{low}, {high}] m (the robot's diameter to the widest at which {where})"
    )
    return optional(rule, "None")


def _start_rule(cfg: WorldConfig) -> Rule:
    layout = cfg.layout_data
    n_obs = layout.obstacles.count if cfg.n_obstacles is None else cfg.n_obstacles
    if not (n_obs or layout.barriers):
        return START_DISTANCE
    words = (
        f"None in a world with obstacles or barriers, which the free places do not avoid (layout "
        f"{layout.name!r} has {n_obs} obstacle(s) and {len(layout.barriers)} barrier(s); n_obstacles=0 lifts it)"
    )
    return Rule(words, lambda x: x is None, "choice", optional=True, choices=(None,))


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
        neighbour_motion: each robot also observes its nearest neighbour's heading relative
            to its own (cos, sin), its forward speed (m/s) and whether it is on its goal (1:
            parked), as a robot would hear them from a teammate's broadcast. Off by default,
            so existing checkpoints keep their observation.
        door_beacon: each robot also observes its nearest door (position, open flag, time to
            the next switch), as a door with a status light would show it.
        door_hold: a door due to close stays open while a robot stands in its doorway, as
            automatic doors with a presence sensor do.
        door_period: overrides every door's period range (s), e.g. ``(4.0, 6.0)``.
        start_distance: ``(low, high)`` (m): each robot starts anywhere in the arena at a
            straight-line distance from its own goal in that range (a free place clear of the
            walls and of the other robots; the nearest such distance when none lies in the range),
            instead of in its layout's start region: the stages of a reverse curriculum, which
            start near the goal and move away. ``None`` (default): the layout's start regions.
            Not with obstacles or barriers, which the free places do not avoid.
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
            for this discount. In an experiment it is ``env.gamma``, which ``configs/env/mingle.yaml``
            sets to ``${train.gamma}`` (an override of either shows in the run's ``config.yaml``).
        time_in_state: the global state ends with the share of the episode still to run (1 at
            the start, 0 at the horizon), so a critic can tell how much time is left.
        time_in_obs: each robot's observation also ends with that share (off by default: the
            actor then acts on what a robot senses only).
        idle_speed: below this speed (m/s) and ``idle_turn_rate`` (rad/s) a robot away from
            its goal counts as idle.
        idle_turn_rate: the turn rate (rad/s) below which, with ``idle_speed``, a robot counts as idle.
        blocked_distance: a robot is blocked when something is this close (m, from its centre)
            within ``blocked_sector`` degrees either side of its heading and it makes less
            than ``idle_speed`` of progress towards its goal.
        blocked_sector: half-width (degrees) of the sector ahead, either side of the heading, whose
            LiDAR beams ``blocked_distance`` is measured along.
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

    layout: str | Mapping[str, Any] | Layout = _rule(LAYOUT, "doors", listed=True, stage=True)
    n_agents: int = _rule(derived(count(1), _agents_rule), 4, listed=True, stage=True)
    robot: str = _rule(one_of(*sorted(ROBOTS)), "burger", listed=True)
    dt: float = _rule(POSITIVE, 0.1)
    n_rays: int = _rule(count(1, LDS01_BEAMS), 24, listed=True)
    lidar_noise_std: float = _rule(number(0), 0.0, listed=True, stage=True)
    lidar_dropout: float = _rule(number(0, 1, high_open=True), 0.0, listed=True, stage=True)
    lidar_occluded: tuple[tuple[float, float], ...] = _rule(SECTORS, ())
    goal_radius: float = _rule(POSITIVE, 0.1)
    neighbour_range: float = _rule(POSITIVE, 3.5)
    neighbour_motion: bool = _rule(FLAG, False)
    door_beacon: bool = _rule(FLAG, True)
    door_hold: bool = _rule(FLAG, True)
    door_period: tuple[float, float] | None = _rule(DOOR_PERIOD, None, stage=True)
    start_distance: tuple[float, float] | None = _rule(derived(START_DISTANCE, _start_rule), None, stage=True)
    door_open_fraction: float | None = _rule(optional(number(0, 1), "None"), None, stage=True)
    n_obstacles: int | None = _rule(derived(optional(count(0), "None"), _obstacles_rule), None, stage=True)
    goal_spacing: float | None = _rule(derived(optional(POSITIVE, "None"), _spacing_rule), None, stage=True)
    team_reward: bool = _rule(FLAG, False, listed=True)
    terminate_on_success: bool = _rule(FLAG, False)
    max_steps: int | None = _rule(optional(count(1, STEPS_MAX), "None"), None, listed=True, stage=True)
    gamma: float = _rule(number(0, 1, low_open=True), 0.99, listed=True)
    time_in_state: bool = _rule(FLAG, True)
    time_in_obs: bool = _rule(FLAG, False)
    idle_speed: float = _rule(POSITIVE, 0.02)
    idle_turn_rate: float = _rule(POSITIVE, 0.1)
    blocked_distance: float = _rule(POSITIVE, 0.3)
    blocked_sector: float = _rule(number(0, 180, low_open=True), 30.0)
    safety_margin: float = _rule(POSITIVE, 0.1)
    safety_filter: bool = _rule(FLAG, False, listed=True)
    safety_gain: float = _rule(POSITIVE, 2.0)
    deadlock_s: float = _rule(POSITIVE, 3.0)
    idle_report_s: float = _rule(POSITIVE, 2.0)
    stuck_s: float = _rule(POSITIVE, 3.0)
    spacing: float = _rule(POSITIVE, 0.3)
    reward: Mapping[str, float] = _rule(WEIGHTS, dict, listed=True)
    reward_terms: Mapping[str, Any] = _rule(TERMS, dict)

    @classmethod
    def from_kwargs(cls, kwargs: Mapping[str, Any]) -> WorldConfig:
        """Build from keyword arguments, rejecting unknown ones by name."""
        allowed = {f.name for f in fields(cls)}
        unknown = sorted(set(kwargs) - allowed)
        if unknown:
            raise ValueError(f"unknown world option(s) {unknown}; allowed: {sorted(allowed)}")
        return cls(**kwargs)

    def __post_init__(self) -> None:
        """Every option against its rule, then the ranges that depend on other options (what
        the layout holds), then the user-written reward terms, called once on a test view:
        all before any robot is built."""
        for f in fields(self):
            rule, value = f.metadata["rule"], getattr(self, f.name)
            if not rule.ok(value):
                raise ValueError(f"{f.name} must be {rule.allowed}, got {value!r}")
        try:  # a layout dict's own checks; an unknown name lists the known ones
            load_layout(self.layout)
        except ValueError as err:
            if not isinstance(self.layout, Mapping):
                raise
            shown = repr(dict(self.layout))
            shown = shown if len(shown) <= 200 else shown[:200] + "...}"
            raise ValueError(f"layout={shown} is not a layout: {err}") from None
        self.lidar  # noqa: B018  (the LiDAR's own checks)
        known = set(DEFAULT_REWARD_WEIGHTS) | set(self.reward_terms)
        unknown = sorted(set(self.reward) - known)
        if unknown:
            raise ValueError(
                f"unknown reward term(s) {unknown} in reward={dict(self.reward)!r}; allowed: {sorted(known)}"
            )
        for f in fields(self):  # what the layout holds: n_agents, n_obstacles, goal_spacing
            rule, value = f.metadata["rule"], getattr(self, f.name)
            if rule.derive is not None and value is not None:
                rule = rule.derive(self)
                if not rule.ok(value) or (f.name == "goal_spacing" and not self._goals_fit(value)):
                    raise ValueError(f"{f.name} must be {rule.allowed}, got {value!r}")
        check_terms(self.reward_terms, self)

    # ------------------------------------------------------------ what a layout holds
    def _places(self, rect: Rect, radius: float, pitch: float) -> int:
        """How many bodies of ``radius`` the scenario's grid of ``pitch`` puts in ``rect`` (the
        grid the scenario spawns on, so that the check and the spawn agree)."""
        layout = self.layout_data
        walls = torch.tensor(layout.walls, dtype=torch.float32)
        return len(grid_places(rect, radius, pitch, walls, layout.half_size)[0])

    def _regions(self, n: int) -> dict[tuple[str, Rect], int]:
        """(kind, region) -> how many of ``n`` robots start (``"spawn"``) or find their goal there."""
        routes, out = self.layout_data.routes, {}
        for i in range(n):
            route = routes[i % len(routes)]
            for key in (("spawn", route.spawn), ("goal", route.goal)):
                out[key] = out.get(key, 0) + 1
        return out

    @cached_property
    def max_agents(self) -> int:
        """The largest team the layout holds (goals no farther apart than the default pitch)."""
        r = self.spec.radius
        pitch = 2 * r + 0.1
        goal_pitch = min(pitch, self.goal_spacing or pitch)
        routes, used, room = self.layout_data.routes, {}, {}
        for n in range(10**6):
            route = routes[n % len(routes)]
            for key in (("spawn", route.spawn), ("goal", route.goal)):
                if key not in room:
                    room[key] = self._places(key[1], r, goal_pitch if key[0] == "goal" else pitch)
                used[key] = used.get(key, 0) + 1
                if used[key] > room[key]:
                    return n
        return n

    @cached_property
    def max_obstacles(self) -> int:
        """The most round obstacles the layout's obstacle region holds (0 without one)."""
        obstacles, r = self.layout_data.obstacles, self.spec.radius
        if obstacles.region is None:
            return 0
        lo, hi = obstacles.radius
        several = self._places(obstacles.region, hi, 2 * hi + 2 * r)  # two or more: the largest is hi
        if several >= 2:
            return several
        return 1 if self._places(obstacles.region, 0.5 * (lo + hi), lo + hi + 2 * r) >= 1 else 0

    def _goals_fit(self, pitch: float) -> bool:
        r = self.spec.radius
        return all(
            m <= self._places(rect, r, pitch)
            for (kind, rect), m in self._regions(self.n_agents).items()
            if kind == "goal"
        )

    @cached_property
    def max_goal_spacing(self) -> float:
        """The widest ``goal_spacing`` (m) at which every goal region holds its ``n_agents`` goals
        (inf where each robot has a region of its own)."""
        r, half, widest = self.spec.radius, self.layout_data.half_size, math.inf
        for (kind, ((x0, y0), (x1, y1))), m in self._regions(self.n_agents).items():
            if kind != "goal" or m <= 1:
                continue
            edge = r + CLEARANCE  # the grid's span, as grid_places clips it
            w = min(x1, half[0] - edge) - max(x0, -half[0] + edge)
            h = min(y1, half[1] - edge) - max(y0, -half[1] + edge)
            # the grid changes only where the pitch crosses span / k: try each, widest first
            cuts = sorted({s / k for s in (w, h) if s > 0 for k in range(1, int(s / (2 * r)) + 2)}, reverse=True)
            rect = ((x0, y0), (x1, y1))
            below = (math.floor(c * (1 - 1e-9) * 1e4) / 1e4 for c in cuts if c >= 2 * r)  # just below a cut
            widest = min(widest, next((p for p in below if m <= self._places(rect, r, p)), 2 * r))
        return widest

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

    @cached_property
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


DOC_SECTIONS = ("Args:", "Attributes:")  # the headers under which a class documents its options
_ROLE = re.compile(r":[\w:]+:`(~?)([^`]+)`")  # a Sphinx role, :class:`~a.b.C`, shown as code (``C``)


def option_meanings(cls: type | None = None) -> dict[str, str]:
    """Each option's meaning, from the ``Attributes:`` (or ``Args:``) entries of the docstrings of
    ``cls`` (default :class:`WorldConfig`) and its bases, nearest first: ``name: meaning``, over
    several indented lines joined into one, Sphinx roles as code."""
    out: dict[str, str] = {}
    for klass in (cls or WorldConfig).__mro__:
        for name, text in _doc_entries(inspect.cleandoc(klass.__dict__.get("__doc__") or "")).items():
            out.setdefault(name, _ROLE.sub(_role_as_code, text))
    return out


def _role_as_code(m: re.Match) -> str:
    """A Sphinx role as a code span: ``~`` keeps the last part of the name, as Sphinx shows it."""
    return f"``{m.group(2).rsplit('.', 1)[-1] if m.group(1) else m.group(2)}``"


def _doc_entries(doc: str) -> dict[str, str]:
    """``name -> meaning`` of the entries under a docstring's ``Args:``/``Attributes:`` header."""
    entries: dict[str, list[str]] = {}
    indent, name = None, None
    lines = doc.splitlines()
    start = next((i + 1 for i, line in enumerate(lines) if line.strip() in DOC_SECTIONS), len(lines))
    for line in lines[start:]:
        if not line.strip():
            continue
        depth = len(line) - len(line.lstrip())
        indent = depth if indent is None else indent
        if depth < indent:  # the section has ended
            break
        entry = re.fullmatch(r"(\w+): (.*)", line.strip()) if depth == indent else None
        if entry:
            name = entry.group(1)
            entries[name] = [entry.group(2)]
        elif name is not None:  # a continuation line of the entry above
            entries[name].append(line.strip())
    return {k: " ".join(v) for k, v in entries.items()}


def _cell(text: str) -> str:
    """``text`` as one Markdown table cell (a ``|`` would end the cell)."""
    return text.replace("|", "\\|")


def options_table() -> str:
    """A Markdown table of every world option as declared: its name, default, what it allows
    (units in the allowed range's words) and its meaning (:class:`WorldConfig`'s docstring).

    Raises ``ValueError`` naming any option the docstring does not document.
    """
    meanings = option_meanings()
    missing = [f.name for f in fields(WorldConfig) if f.name not in meanings]
    if missing:
        raise ValueError(
            f"world option(s) {missing} have no entry in WorldConfig's docstring: add `name: meaning` under Attributes:"
        )
    rows = ["| option | default | allowed | meaning |", "| --- | --- | --- | --- |"]
    for f in fields(WorldConfig):
        default = f.default_factory() if f.default_factory is not MISSING else f.default
        cells = (f"`{f.name}`", f"`{default!r}`", f.metadata["rule"].allowed, meanings[f.name])
        rows.append("| " + " | ".join(map(_cell, cells)) + " |")
    return "\n".join(rows)
