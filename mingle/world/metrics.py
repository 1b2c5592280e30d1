"""What is measured at every step, and the one definition of success.

All contacts are geometric: a robot touches another robot when their centres are closer
than the sum of their radii, and touches a wall, door, barrier or obstacle when its
centre is closer to it than its radius. Nothing is counted from the physics engine.

**Success.** An episode succeeds when, at some step, every robot is on its goal (centre
within ``goal_radius``) at the same time. The per-step ``success`` flag turns on at that
step and stays on for the rest of the episode; evaluation reads it at the last step.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields

import torch
from torch import Tensor


@dataclass
class StepView:
    """The world after one step, batched: [B] per environment, [B, N] per robot.

    Positions (m) are world-frame; ``lidar`` is what the robots read (m), ``front_range``
    the true distance to the nearest thing ahead (m). Boolean flags are per robot.
    """

    t: Tensor  # [B] elapsed time (s)
    pos: Tensor  # [B, N, 2]
    heading: Tensor  # [B, N] (rad)
    speed: Tensor  # [B, N] forward speed (m/s)
    turn_rate: Tensor  # [B, N] (rad/s)
    goal: Tensor  # [B, N, 2]
    dist: Tensor  # [B, N] distance to goal (m)
    prev_dist: Tensor  # [B, N] distance to goal one step earlier (m)
    lidar: Tensor  # [B, N, n_rays]
    front_range: Tensor  # [B, N]
    on_goal: Tensor
    arrived: Tensor  # reached the goal at least once this episode
    newly_arrived: Tensor  # first arrival happened at this step
    contact_agent: Tensor
    contact_wall: Tensor
    contact_obstacle: Tensor
    clearance: Tensor  # [B, N] gap (m) to the nearest wall, door, barrier, obstacle or robot
    neighbour_gap: Tensor  # [B, N] gap (m) to the nearest other robot (inf when alone)
    stalled_s: Tensor  # [B, N] time (s) away from the goal without progress towards it at any step
    dist_window: Tensor  # [B, N, W + 1] distance to goal (m) over the last W steps, oldest first
    time_left: Tensor  # [B] share of the episode still to run, 1 at a reset, 0 at the horizon
    terminal: Tensor  # [B] True at a true terminal (all on goal with terminate_on_success)
    idle: Tensor
    blocked: Tensor
    dt: float
    safety_margin: float  # m
    max_speed: float  # the robot's top forward speed (m/s)
    deadlock_s: float  # window (s) over which the deadlock term measures net progress
    min_net_progress: float  # m of net progress over the window below which a robot is deadlocked
    gamma: float  # the learner's discount, for the potential-based progress term
    spacing: float  # robot-to-robot gap (m) the spacing term asks for
    radius: float  # the robots' radius (m)
    filter_cut: Tensor  # [B, N] forward speed (m/s) the safety filter cut from this step's command


@dataclass(frozen=True)
class StepMetric:
    """A per-robot flag or measure in every step's info (float; 1.0 means true): ``value`` of the
    step's view and the episode's record so far (``time_to_goal`` [B, N] s, ``success`` [B]),
    [B, N]. ``summary``: how :func:`episode_metrics` reports it under its own name: ``"mean"``
    (over the episode's steps and robots), ``"min"`` (the smallest value of the episode, nan
    if it is never finite), ``"count"`` (times the flag turned on, summed over the robots) or
    ``None`` (the built-ins, which it reads by name). ``meaning``: what one step's value says, in
    words with units, for :func:`metrics_table`."""

    value: Callable[[StepView, Mapping[str, Tensor]], Tensor]
    summary: str | None = None
    meaning: str = ""


#: The per-step metrics by name, in the order of each step's info: declared here, once.
STEP_METRICS: dict[str, StepMetric] = {
    "on_goal": StepMetric(
        lambda v, r: v.on_goal,
        meaning="1 while the robot's centre is within ``goal_radius`` (m) of its goal; ``deadlock_rate`` "
        "reads it at the last step",
    ),
    "arrived": StepMetric(
        lambda v, r: v.arrived,
        meaning="1 from the robot's first step on its goal to the end of the episode, even after it leaves; "
        "``arrival_rate`` is the share of the team with it at the last step",
    ),
    "time_to_goal": StepMetric(
        lambda v, r: r["time_to_goal"],  # s, since the reset, of the first arrival
        meaning="seconds from the reset to the robot's first arrival (the time so far until it arrives); "
        "``time_to_goal_s`` and ``mean_time_to_goal_s`` read it at the last step, for the robots that arrived",
    ),
    "collision_agent": StepMetric(
        lambda v, r: v.contact_agent,
        meaning="1 while the robot touches another robot (centres closer than the sum of the radii); "
        "``collisions_agent_agent`` counts the contacts begun, ``collision_free_rate`` the episodes with none",
    ),
    "collision_wall": StepMetric(
        lambda v, r: v.contact_wall,
        meaning="1 while the robot touches a wall (its centre closer to it than its radius); "
        "``collisions_agent_wall`` counts the contacts begun",
    ),
    "collision_obstacle": StepMetric(
        lambda v, r: v.contact_obstacle,
        meaning="1 while the robot touches a door, a barrier or a round obstacle; "
        "``collisions_agent_obstacle`` counts the contacts begun",
    ),
    "idle": StepMetric(
        lambda v, r: v.idle,
        meaning="1 while the robot is away from its goal, slower than ``idle_speed`` (m/s) and turning slower "
        "than ``idle_turn_rate`` (rad/s); ``idle_agents`` counts the robots idle for ``idle_report_s`` "
        "in total, and ``deadlock_rate`` reads it",
    ),
    "blocked": StepMetric(
        lambda v, r: v.blocked,
        meaning="1 while the robot is away from its goal, something lies within ``blocked_distance`` (m) "
        "in the ``blocked_sector`` ahead and it gains less than ``idle_speed * dt`` m towards its goal; "
        "``blocked_agents`` counts the robots blocked for ``idle_report_s`` in total, and ``deadlock_rate`` reads it",
    ),
    "success": StepMetric(
        lambda v, r: r["success"][:, None].expand_as(v.on_goal),
        meaning="1 for every robot from the first step at which the whole team is on its goals to the end "
        "of the episode; ``success_rate`` reads it at the last step",
    ),
    # what the assignment's refinements target (issue 29): leaving the goal, and crowding
    "overshoots": StepMetric(
        lambda v, r: v.arrived & ~v.on_goal,  # left the goal after arriving
        summary="count",
        meaning="1 while the robot is off its goal after having arrived on it (it overshot or drove away)",
    ),
    "crowded": StepMetric(
        lambda v, r: v.neighbour_gap < v.spacing,  # gap below ``spacing``
        summary="mean",
        meaning="1 while the gap to the nearest other robot (m, surface to surface) is below ``spacing``",
    ),
    "min_gap_m": StepMetric(
        lambda v, r: v.neighbour_gap,  # m to the nearest robot
        summary="min",
        meaning="the gap (m, surface to surface) to the nearest other robot, inf when the robot is alone",
    ),
    "filter_cut": StepMetric(
        lambda v, r: v.filter_cut,  # m/s; 0 without the safety filter
        summary="mean",
        meaning="the forward speed (m/s) the safety filter cut from the robot's command this step (0 without it)",
    ),
}
#: Their names (the keys every step's info holds besides the reward terms).
METRIC_KEYS = tuple(STEP_METRICS)


#: What each ``summary`` gives per episode, in words, for :func:`metrics_table`.
SUMMARIES = {
    "mean": "its mean over the episode's steps and robots",
    "min": "its smallest value in the episode (nan if never finite)",
    "count": "the times it turned on, summed over the robots",
    None: "built in: the episode metrics its meaning names",
}


def metrics_table() -> str:
    """A Markdown table of every declared :data:`STEP_METRICS`: its name, how
    :func:`episode_metrics` summarises it per episode and what one step's value means."""
    rows = ["| metric | per episode | meaning |", "| --- | --- | --- |"]
    for name, m in STEP_METRICS.items():
        summary = SUMMARIES[m.summary] if m.summary is None else f"`{name}`: {SUMMARIES[m.summary]}"
        cells = (f"`{name}`", summary, m.meaning)
        rows.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(rows)


def step_metrics(view: StepView, record: Mapping[str, Tensor]) -> dict[str, Tensor]:
    """Every declared :data:`STEP_METRICS` of one step, [B, N] floats."""
    return {name: m.value(view, record).float() for name, m in STEP_METRICS.items()}


def merge(mask: Tensor, new: StepView, old: StepView) -> StepView:
    """``new`` where ``mask`` [B] is True, ``old`` elsewhere (for partial resets)."""
    out = {}
    for f in fields(StepView):
        a, b = getattr(new, f.name), getattr(old, f.name)
        if isinstance(a, Tensor):
            m = mask.view(-1, *([1] * (a.dim() - 1)))
            a = torch.where(m, a, b)
        out[f.name] = a
    return StepView(**out)


def idle_flags(speed: Tensor, turn_rate: Tensor, on_goal: Tensor, idle_speed: float, idle_turn_rate: float) -> Tensor:
    """Away from the goal and neither driving nor turning."""
    return ~on_goal & (speed.abs() < idle_speed) & (turn_rate.abs() < idle_turn_rate)


def blocked_flags(
    front_range: Tensor, progress: Tensor, on_goal: Tensor, blocked_distance: float, min_progress: float
) -> Tensor:
    """Away from the goal, something close ahead, and less than ``min_progress`` (m) gained this step."""
    return ~on_goal & (front_range < blocked_distance) & (progress < min_progress)


def stall_clock(previous: Tensor, progress: Tensor, on_goal: Tensor, dt: float, min_progress: float) -> Tensor:
    """Seconds each robot has spent away from its goal gaining less than ``min_progress`` (m)
    per step: ``previous + dt`` while stalled, 0 as soon as it progresses or is on its goal."""
    stalled = ~on_goal & (progress < min_progress)
    return torch.where(stalled, previous + dt, torch.zeros_like(previous))


def episode_metrics(rollout, dt: float = 0.1, min_idle_s: float = 2.0, stuck_s: float = 3.0) -> dict[str, torch.Tensor]:
    """Every metric of :func:`summarize`, episode by episode, from a rollout TensorDict [B, T].

    Returns tensors [B], one value per episode under the same keys as :func:`summarize`, so
    that their mean over episodes is the summary: ``success_rate``, ``collision_free_rate``
    and ``deadlock_rate`` are 0 or 1, ``arrival_rate`` is the share of the team that arrived,
    ``mean_return`` the mean over robots, collisions, ``idle_agents`` and ``blocked_agents``
    are counts, and ``mean_time_to_goal_s`` is the mean over the robots that arrived (nan if
    none did). ``time_to_goal_s`` [B, N] holds each robot's own time to goal (s), nan for a
    robot that never arrived. The arguments are those of :func:`summarize`.
    """
    if dt <= 0 or min_idle_s < 0:
        raise ValueError(f"dt must be > 0 and min_idle_s >= 0 (s), got dt={dt}, min_idle_s={min_idle_s}")
    info = rollout["next", "agents", "info"]
    done = rollout["next", "done"].squeeze(-1)  # [B, T]
    b, t = done.shape
    steps = torch.arange(t, device=done.device).expand(b, t)
    last = torch.where(done.any(-1), done.float().argmax(-1), torch.full((b,), t - 1, device=done.device))
    live = (steps <= last[:, None]).unsqueeze(-1)  # [B, T, 1]
    at_end = last.view(b, 1, 1, 1).expand(b, 1, *info["success"].shape[2:])

    def final(key: str) -> Tensor:
        return info[key].gather(1, at_end).squeeze(1).squeeze(-1)  # [B, N]

    def flag(key: str) -> Tensor:
        return info[key].squeeze(-1) * live  # [B, T, N]

    def onsets(key: str) -> Tensor:
        x = flag(key)
        begun = torch.cat([x[:, :1], (x[:, 1:] - x[:, :-1]).clamp(min=0)], 1)
        return begun.sum((1, 2))  # [B]

    window = max(1, round(stuck_s / dt))
    back = (last[:, None] - torch.arange(window, device=done.device)).clamp_min(0)  # [B, W]
    stuck_now = (flag("idle") + flag("blocked")).clamp(max=1)
    stuck = stuck_now.gather(1, back[..., None].expand(-1, -1, stuck_now.shape[-1])).amin(1)  # [B, N]
    deadlocked = ((stuck > 0) & ~final("on_goal").bool()).any(-1)
    reward = (rollout["next", "agents", "reward"].squeeze(-1) * live).sum(1)  # [B, N]
    arrived = final("arrived").bool()
    ttg = torch.where(arrived, final("time_to_goal"), torch.full_like(reward, float("nan")))  # [B, N] s
    n_arrived = arrived.sum(-1)
    mean_ttg = torch.where(n_arrived > 0, ttg.nan_to_num(0.0).sum(-1) / n_arrived.clamp_min(1), float("nan"))
    any_contact = sum(flag(k) for k in ("collision_agent", "collision_wall", "collision_obstacle")).sum((1, 2))
    summaries = {  # how a declared metric is summarised over the episode's live steps and robots
        "mean": lambda k: flag(k).sum((1, 2)) / (live.sum((1, 2)) * info[k].shape[2]),
        "min": lambda k: _episode_min(info[k].squeeze(-1), live),
        "count": lambda k: onsets(k).float(),
    }
    extra = {
        name: summaries[m.summary](name)
        for name, m in STEP_METRICS.items()
        if m.summary is not None and name in info.keys()
    }
    return {
        **extra,
        "success_rate": final("success")[:, 0].float(),
        "mean_return": reward.mean(-1),
        "arrival_rate": arrived.float().mean(-1),
        "mean_time_to_goal_s": mean_ttg,
        "collisions_agent_agent": onsets("collision_agent").float(),
        "collisions_agent_wall": onsets("collision_wall").float(),
        "collisions_agent_obstacle": onsets("collision_obstacle").float(),
        "collision_free_rate": (any_contact == 0).float(),
        "idle_agents": ((flag("idle").sum(1) * dt) >= min_idle_s).sum(-1).float(),
        "blocked_agents": ((flag("blocked").sum(1) * dt) >= min_idle_s).sum(-1).float(),
        "deadlock_rate": deadlocked.float(),
        "time_to_goal_s": ttg,
    }


def _episode_min(x: Tensor, live: Tensor) -> Tensor:
    """The smallest finite value of each episode's live steps [B, T, N] -> [B], nan if none."""
    x = torch.where(live & x.isfinite(), x, torch.full_like(x, float("inf"))).flatten(1).amin(-1)
    return torch.where(x.isfinite(), x, torch.full_like(x, float("nan")))


def summarize(rollout, dt: float = 0.1, min_idle_s: float = 2.0, stuck_s: float = 3.0) -> dict[str, float]:
    """Episode metrics from a rollout TensorDict [B, T] that starts at a reset.

    Each environment's episode runs to its first ``done`` (or to the end of the rollout).
    Returns the success rate (see the module's definition), the mean return per robot,
    mean time-to-goal (s) of robots that arrived, the share of robots that arrived,
    contacts begun per episode by type (counted for each robot involved), the share of
    episodes without any contact, and the mean number of robots per episode that were
    idle, or blocked, for at least ``min_idle_s`` seconds in total (``dt``: control period, s),
    and the deadlock rate: the share of episodes that end with some robot away from its goal
    and idle or blocked for every step of the last ``stuck_s`` seconds (a metric; the ``deadlock``
    reward term has its own window, ``deadlock_s``). Evaluation passes the world's own
    ``WorldConfig.idle_report_s`` and ``stuck_s``.
    :func:`episode_metrics` gives the same metrics episode by episode.

    >>> import mingle
    >>> env = mingle.make_env(layout="corridor", n_agents=2, num_envs=4, seed=0)
    >>> out = summarize(env.rollout(300, policy=mingle.go_to_goal(env)))
    >>> out["episodes"], 0.0 <= out["success_rate"] <= 1.0
    (4.0, True)

    Defined in chapter 3 (the Mingle world).
    """
    per = episode_metrics(rollout, dt=dt, min_idle_s=min_idle_s, stuck_s=stuck_s)
    ttg = per.pop("time_to_goal_s")
    arrived = ~ttg.isnan()
    out = {"episodes": float(ttg.shape[0])}
    out.update({k: v.mean().item() for k, v in per.items()})
    # over every robot that arrived, not the mean of per-episode means: episodes weigh by arrivals
    out["mean_time_to_goal_s"] = ttg[arrived].mean().item() if arrived.any() else float("nan")
    return out


def metric_options(cfg) -> dict[str, float]:
    """The world's own metric thresholds (s) from its :class:`~mingle.world.config.WorldConfig`,
    as :func:`summarize`'s keyword arguments."""
    return {"dt": cfg.dt, "min_idle_s": cfg.idle_report_s, "stuck_s": cfg.stuck_s}
