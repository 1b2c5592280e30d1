"""The reward as a sum of named, weighted terms.

Each term maps a :class:`~mingle.world.metrics.StepView` to a [B, N] tensor; the world
multiplies it by its weight (``WorldConfig.reward``), sums the terms into each robot's
reward and logs every weighted term in the info as ``reward_<name>``. A term is declared once,
by :func:`term` beside its function: its default weight, its formula for the table below and
whether the penalty warm-up scales it; :data:`TERMS`, :data:`DEFAULT_REWARD_WEIGHTS`,
:data:`PENALTIES` and this table all come from that one declaration.

{terms}

``progress`` is potential-based shaping (Ng, Harada and Russell, 1999) for the discount
``gamma`` the learner uses: with ``Phi(s) = -w d``, its discounted sum over any trajectory
telescopes to ``gamma^T Phi(s_T) - Phi(s_0)``, so with ``Phi = 0`` at true terminals and the
value bootstrapped at the time limit it leaves every policy's ranking unchanged. The
constant in ``Phi`` is free; ``Phi = -w d`` is chosen so that it vanishes on the goal: a
robot waiting on its goal earns nothing from the term, and setting ``Phi = 0`` at a terminal
(every robot on its goal) changes it by at most ``w * goal_radius``.

Potential-based shaping cannot say "hurry": a robot that stands still earns
``(1 - gamma) w d`` per step, exactly what it forgoes in discounted potential. ``distance``
is the cost that says it, on purpose and by name: ``-w d`` per step changes what is optimal
(closer sooner). With ``w_distance = (1 - gamma) * w_progress`` the two add up to
``w (d_prev - d)``, the γ = 1 form kept as ``distance_progress``, which is what the kit
rewarded before ``progress`` was made potential-based for γ < 1. The other terms change what
is optimal too: ``time`` asks for speed, ``overshoot`` for a gentle arrival,
``coordination`` for the team to finish together (every robot pays for each teammate still
travelling, so no robot gains when another fails), ``blocking`` for a parked robot to make way
for a teammate it holds up. Shaping that is not potential-based can
be farmed: paying only for approach, ``max(0, d_prev - d)``, pays a robot to drive back and
forth, as chapter 6 shows; ``deadlock`` measures net progress over a window so that rocking
back and forth does not reset it.

A user-written term is any function of the view returning [B, N], passed by name
(``make_env(reward_terms={"mine": fn}, reward={"mine": 0.5})``) or, from a config, as an
import path ``"package.module:function"``; its weight defaults to 1.
"""

from __future__ import annotations

import functools
import importlib
import inspect
import sys
from collections.abc import Callable, Mapping
from dataclasses import fields
from typing import Any

import torch
from torch import Tensor

from .metrics import StepView

RewardTerm = Callable[[StepView], Tensor]


#: The built-in terms by name, in the order they are summed and logged; :func:`term` adds each.
TERMS: dict[str, RewardTerm] = {}
#: Each term's default weight, kept in step with :data:`TERMS` by :func:`term`.
DEFAULT_REWARD_WEIGHTS: dict[str, float] = {}


def term(
    weight: float, formula: str, penalty: bool = False, note: str = "", name: str | None = None
) -> Callable[[RewardTerm], RewardTerm]:
    """Declare a built-in reward term, once: ``@term(weight, formula)`` above its function
    (named ``name``, or the function's own name) gives it its default ``weight``, its row in
    the module's table (``formula`` per robot and step, lines split at ``\\n``; ``note`` after
    its name) and, with ``penalty``, a place in the warm-up (:data:`PENALTIES`)."""

    def declare(fn: RewardTerm) -> RewardTerm:
        key = name or fn.__name__
        if key in TERMS:
            raise ValueError(f"reward term {key!r} is declared twice")
        fn.default_weight, fn.formula, fn.penalty, fn.note = float(weight), formula, penalty, note
        TERMS[key], DEFAULT_REWARD_WEIGHTS[key] = fn, float(weight)
        return fn

    return declare


def forget(name: str) -> None:
    """Undo :func:`term` for ``name`` (a term declared for a while, as the tests do)."""
    TERMS.pop(name)
    DEFAULT_REWARD_WEIGHTS.pop(name)


def terms_table() -> str:
    """The reStructuredText table of every declared term: name, formula, default weight."""
    rows = []
    for key, fn in TERMS.items():
        lines = fn.formula.split("\n")
        head = f"``{key}``" + (f" ({fn.note})" if fn.note else "")
        rows.append((head, lines[0], f"{fn.default_weight:g}"))
        rows += [("", line, "") for line in lines[1:]]
    heads = ("term", "formula (per robot, per step)", "default w")
    widths = [max(len(r[k]) for r in [heads, *rows]) for k in range(3)]
    rule = "  ".join("=" * w for w in widths)
    text = ["  ".join(c.ljust(w) for c, w in zip(r, widths, strict=True)).rstrip() for r in [heads, *rows]]
    return "\n".join([rule, text[0], rule, *text[1:], rule])


@term(
    10.0,
    "``w * (d_prev - gamma * d)``: ``gamma Phi(s')``\n``- Phi(s)`` with ``Phi = -w d``, d = distance to\n"
    "goal (m); ``Phi = 0`` at a true terminal",
    note="potential-based",
)
def progress(v: StepView) -> Tensor:
    # gamma * Phi(s') - Phi(s) with Phi = -d (the weight scales Phi); Phi = 0 after a terminal
    after = torch.where(v.terminal[:, None], torch.zeros_like(v.dist), v.gamma * v.dist)
    return v.prev_dist - after


@term(0.1, "``-w * d`` (m); 0.1 = (1 - gamma) * 10")
def distance(v: StepView) -> Tensor:
    return -v.dist


@term(0.0, "``w * (d_prev - d)``: the γ = 1 version")
def distance_progress(v: StepView) -> Tensor:
    return v.prev_dist - v.dist


@term(5.0, "``w`` on the first arrival of the episode")
def goal(v: StepView) -> Tensor:
    return v.newly_arrived.float()


@term(1.0, "``-w`` while touching another robot", penalty=True)
def collision_agent(v: StepView) -> Tensor:
    return -v.contact_agent.float()


@term(1.0, "``-w`` while touching a wall", penalty=True)
def collision_wall(v: StepView) -> Tensor:
    return -v.contact_wall.float()


@term(1.0, "``-w`` while touching a door/barrier/obstacle", penalty=True)
def collision_obstacle(v: StepView) -> Tensor:
    return -v.contact_obstacle.float()


@term(0.01, "``-w`` while away from the goal")
def time(v: StepView) -> Tensor:
    return -(~v.on_goal).float()


@term(
    0.0, "``-w * clip(1 - c / m, 0, 1)``, c = clearance to\nthe nearest thing (m), m = ``safety_margin``", penalty=True
)
def proximity(v: StepView) -> Tensor:
    return -(1.0 - v.clearance / v.safety_margin).clamp(0.0, 1.0)


@term(0.0, "``-w * (1[left the goal after arriving]``\n``+ 1[on goal] * |v| / v_max)``, v = speed (m/s)")
def overshoot(v: StepView) -> Tensor:
    left = v.arrived & ~v.on_goal
    fast = v.on_goal.float() * (v.speed.abs() / v.max_speed).clamp(0.0, 1.0)
    return -(left.float() + fast)


@term(
    0.0,
    "``-w`` while away from the goal with less than\n``idle_speed * deadlock_s`` m of net progress over\n"
    "the last ``deadlock_s`` (s)",
)
def deadlock(v: StepView) -> Tensor:
    net = v.dist_window[..., 0] - v.dist  # m gained over the window, whatever happened in between
    full = (v.t >= v.deadlock_s - 1e-6)[:, None]  # a whole window since the reset
    return -(~v.on_goal & full & (net < v.min_net_progress)).float()


@term(
    0.0,
    "``-w`` while on the goal with a teammate within\n``spacing`` (m) that ``deadlock`` charges (held)",
)
def blocking(v: StepView) -> Tensor:
    # the robot in the way pays, not the one it holds (``deadlock``'s) nor the whole team
    # (``coordination``'s): per-robot credit for making way
    held = deadlock(v) < 0  # [B, N]; never the robot itself, which is on its goal
    gap = torch.cdist(v.pos, v.pos) - 2 * v.radius  # [B, N, N] surface to surface (m)
    return -(v.on_goal & ((gap < v.spacing) & held[:, None, :]).any(-1)).float()


@term(0.0, "``+w`` while on the goal")
def occupancy(v: StepView) -> Tensor:
    return v.on_goal.float()


@term(0.0, "``-w * u``, u = share of the team not yet arrived,\nthe same for every robot")
def coordination(v: StepView) -> Tensor:
    travelling = (~v.arrived).float().mean(-1, keepdim=True)  # share of the team not yet arrived
    return -travelling.expand_as(v.dist)


@term(0.0, "``-w * clip(1 - g / s, 0, 1)``, g = gap to the\nnearest robot (m), s = ``spacing``")
def spacing(v: StepView) -> Tensor:
    return -(1.0 - v.neighbour_gap / v.spacing).clamp(0.0, 1.0)


@term(0.0, "``-w * c / v_max``, c = forward speed (m/s) the\nsafety filter cut from the command", penalty=True)
def filter_cut(v: StepView) -> Tensor:
    # a robot that keeps pushing into the filter is told so: the cut is what it asked for in vain
    return -(v.filter_cut / v.max_speed).clamp(0.0, 1.0)


@term(
    0.0,
    "``-w * c / v_max`` while another robot is within\n``spacing`` (m); c as in ``filter_cut``",
    penalty=True,
)
def crowd_cut(v: StepView) -> Tensor:
    # the price only where a teammate is what the robot drives into: a wall's or a door's cut
    # costs nothing, so early training, which meets walls at every turn, is not slowed by it
    return filter_cut(v) * (v.neighbour_gap < v.spacing).float()


#: Terms scaled by the training's penalty warm-up (``train.penalty_warmup``): those declared ``penalty=True``.
PENALTIES = tuple(name for name, fn in TERMS.items() if fn.penalty)
#: The safety filter's prices, which ``train.price_from`` holds off until late in training.
PRICES = ("filter_cut", "crowd_cut")
__doc__ = __doc__.replace("{terms}", terms_table())  # noqa: A001  (the table from the declarations)


def _home(term: Any) -> str:
    """The top-level module a callable comes from ('' when it does not say)."""
    while isinstance(term, functools.partial):
        term = term.func
    return (getattr(term, "__module__", None) or "").split(".")[0]


def resolve_terms(terms: Mapping[str, RewardTerm | str]) -> dict[str, RewardTerm]:
    """User-written terms by name: callables as given, ``"module:function"`` imported.

    A term from Python's standard library (``"os:system"``, ``print``) is refused before it is
    ever called: a reward term is a function written for the :class:`StepView`.
    """
    out = {}
    for name, term in terms.items():
        if name in TERMS:
            raise ValueError(f"reward_terms[{name!r}]: {name!r} is a built-in term; give yours another name")
        given = term
        if isinstance(term, str):
            module, _, attr = term.partition(":")
            try:
                term = getattr(importlib.import_module(module), attr)
            except (ImportError, AttributeError, ValueError, TypeError) as err:
                raise ValueError(f"reward_terms[{name!r}]: cannot import {term!r} ('package.module:function')") from err
        if not callable(term) or isinstance(term, type):
            raise ValueError(f"reward_terms[{name!r}] must be a function of the StepView, got {given!r}")
        if _home(term) in sys.stdlib_module_names:
            raise ValueError(
                f"reward_terms[{name!r}] must be a function of the StepView written for it, got {given!r} "
                f"from Python's standard library ({_home(term)})"
            )
        out[name] = term
    return out


def probe_view(n_agents: int, n_rays: int = 24, window: int = 30, batch: int | None = None) -> StepView:
    """A :class:`StepView` of ``batch`` environments (``n_agents + 1`` unless given: never equal to
    ``n_agents``) with every robot 1 m from its goal, standing still: what a user-written term is
    tried on before the world is built."""
    b = n_agents + 1 if batch is None else batch
    per_robot = {"pos": (b, n_agents, 2), "goal": (b, n_agents, 2), "lidar": (b, n_agents, n_rays)}
    per_robot["dist_window"] = (b, n_agents, window + 1)
    flags = {"on_goal", "arrived", "newly_arrived", "contact_agent", "contact_wall", "contact_obstacle", "idle"}
    values = {}
    for f in fields(StepView):
        if f.name in ("t", "time_left", "terminal"):
            values[f.name] = torch.zeros(b, dtype=torch.bool) if f.name == "terminal" else torch.ones(b)
        elif f.name in flags or f.name == "blocked":
            values[f.name] = torch.zeros(b, n_agents, dtype=torch.bool)
        elif f.type in ("Tensor", Tensor):
            values[f.name] = torch.ones(per_robot.get(f.name, (b, n_agents)))
        else:  # the world's constants
            values[f.name] = 0.1 if f.name in ("dt", "safety_margin") else 1.0
    return StepView(**values)


def check_terms(terms: Mapping[str, RewardTerm | str], cfg: Any) -> dict[str, RewardTerm]:
    """:func:`resolve_terms`, each term then called once on a :func:`probe_view` of the world
    ``cfg`` (a :class:`~mingle.world.config.WorldConfig`): a term that cannot take the view, or
    does not return a [B, N] tensor for it, raises ``ValueError`` naming it before the world is built."""
    out = resolve_terms(terms)
    if not out:
        return out
    view = probe_view(cfg.n_agents, cfg.n_rays, cfg.deadlock_steps)
    want = tuple(view.dist.shape)
    for name, term in out.items():
        given = terms[name]
        try:
            inspect.signature(term).bind(view)
        except TypeError as err:
            raise ValueError(f"reward_terms[{name!r}] must take one argument, the StepView; {given!r}: {err}") from None
        except ValueError:  # a builtin without a signature: the call below tells
            pass
        try:
            value = term(view)
        except Exception as err:  # noqa: BLE001 - any failure of user code is reported as the option's
            raise ValueError(
                f"reward_terms[{name!r}] = {given!r} fails on a test StepView: {type(err).__name__}: {err}"
            ) from None
        shape = tuple(value.shape) if isinstance(value, Tensor) else None
        if shape != want:
            got = f"shape {shape}" if shape is not None else type(value).__name__
            raise ValueError(f"reward_terms[{name!r}] must return shape {want} (a [B, N] tensor), got {got}: {given!r}")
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
