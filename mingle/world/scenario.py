"""The Mingle world as a VMAS scenario: TurtleBot3-like robots, LiDAR, doors, rewards, metrics.

Use it any of three ways::

    vmas.make_env(scenario=MingleScenario(), num_envs=64, layout="doors", n_agents=4)
    torchrl.envs.libs.vmas.VmasEnv(scenario=MingleScenario(), num_envs=64, layout="doors")
    mingle.make_env(layout="doors", n_agents=4, num_envs=64, seed=0)

VMAS integrates the robots (``DiffDrive``) and pushes them apart on contact; everything
else - doors, barriers, LiDAR, contacts, rewards and metrics - is computed here, once
per step for all environments and robots together (see :meth:`MingleScenario.post_step`).
"""

from __future__ import annotations

import math

import torch
from torch import Tensor
from vmas.simulator.core import Agent, Landmark, Line, Sphere, World
from vmas.simulator.dynamics.diff_drive import DiffDrive
from vmas.simulator.scenario import BaseScenario
from vmas.simulator.utils import Color

from .config import WorldConfig
from .gates import Barriers, Doors
from .geometry import CLEARANCE, grid_places, point_segment_distance
from .layouts import Rect
from .metrics import (
    METRIC_KEYS,  # noqa: F401  (mingle.world takes it from here)
    StepView,
    blocked_flags,
    idle_flags,
    merge,
    stall_clock,
    step_metrics,
)
from .rewards import resolve_terms, weighted_terms
from .safety import free_distance, limit_speed
from .sensing import cast, corrupt
from .vectors import Part, assemble, slices


def _sample(centres: Tensor, jitter: Tensor, b: int, k: int) -> Tensor:
    """[b, k, 2] positions (m): ``k`` distinct places of ``centres`` per environment, each jittered.

    Draws ``torch.rand`` twice (which places, then the jitter), in that order.
    """
    pick = torch.rand(b, len(centres), device=centres.device).argsort(-1)[:, :k]
    return centres[pick] + (2 * torch.rand(b, k, 2, device=centres.device) - 1) * jitter


class MingleScenario(BaseScenario):
    """Cooperative navigation of differential-drive robots through corridors and doors.

    Scenario keyword arguments are the fields of :class:`~mingle.world.config.WorldConfig`.
    """

    # ------------------------------------------------------------------ construction
    def make_world(self, batch_dim: int, device: torch.device, config: WorldConfig | None = None, **kwargs) -> World:
        if config is not None and kwargs:
            raise ValueError(f"give the world's options either as config= or as keywords, not both: {sorted(kwargs)}")
        cfg = config if config is not None else WorldConfig.from_kwargs(kwargs)
        self.cfg, self.layout, self.spec, self.lidar = cfg, cfg.layout_data, cfg.spec, cfg.lidar
        self.weights = cfg.weights  # the weights in use; scale_terms changes them
        self._base_weights = dict(self.weights)  # as configured
        self.extra_terms = resolve_terms(cfg.reward_terms)
        self.n = n = cfg.n_agents
        self.horizon_s = cfg.horizon * cfg.dt  # the time limit (s)
        self.batch_dim, self.dev = batch_dim, torch.device(device)
        r = self.spec.radius
        hx, hy = self.layout.half_size

        # drag 0 and one substep: DiffDrive then gives each robot exactly the commanded
        # (v, w), as TurtleBot3's onboard velocity controller does.
        world = World(batch_dim, device, dt=cfg.dt, substeps=1, drag=0.0, x_semidim=hx, y_semidim=hy)
        palette = [Color.BLUE, Color.RED, Color.GREEN, Color.ORANGE, Color.PURPLE, Color.BLACK]
        for i in range(n):
            world.add_agent(
                Agent(
                    name=f"agent_{i}",  # the "agent_" prefix makes TorchRL group them as "agents"
                    shape=Sphere(r),
                    u_range=[self.spec.max_linear, self.spec.max_angular],
                    dynamics=DiffDrive(world, integration="rk4"),
                    rotatable=True,
                    color=palette[i % len(palette)],
                )
            )

        # bodies are added walls, doors, barriers, then obstacles; segments() lists the
        # segments in the same order, so a segment's index tells its kind
        walls = torch.tensor(self.layout.walls, dtype=torch.float32)  # [S, 2, 2]
        self.walls = walls.to(self.dev)
        self.wall_entities = self._lines(world, "wall", walls)
        self.doors = Doors(self.layout.doors, batch_dim, self.dev, cfg.door_period, cfg.door_open_fraction)
        self.door_entities = self._lines(world, "door", self.doors.panels.cpu())
        self.barriers = Barriers(self.layout.barriers, batch_dim, self.dev)
        self.bar_entities = self._lines(world, "barrier", self.barriers.base.cpu())

        obstacles = self.layout.obstacles
        n_obs = obstacles.count if cfg.n_obstacles is None else cfg.n_obstacles
        if n_obs and obstacles.region is None:
            raise ValueError(
                f"n_obstacles={n_obs} needs a layout with an obstacles region; {self.layout.name!r} has none"
            )
        radii = type(obstacles)(n_obs, obstacles.radius, obstacles.region).radii()
        self.obs_radius = torch.tensor(radii, dtype=torch.float32, device=self.dev)
        self.obstacle_entities = []
        for k, rad in enumerate(radii):
            lm = Landmark(name=f"obstacle_{k}", shape=Sphere(rad), collide=True, color=Color.GRAY)
            world.add_landmark(lm)
            self.obstacle_entities.append(lm)

        self._build_places(walls, n_obs)
        self._eye = torch.eye(n, dtype=torch.bool, device=self.dev)
        deg = torch.rad2deg(self.lidar.beam_angles(self.dev))
        self._front = (deg <= cfg.blocked_sector) | (deg >= 360.0 - cfg.blocked_sector)
        self._occluded = self.lidar.occlusion_mask(self.dev)
        self._beams = self.lidar.beam_angles(self.dev)
        self._index = {a.name: i for i, a in enumerate(world.agents)}
        self._obs_parts = self._state_parts = None  # the vectors' specs, built on first use
        self._init_state(batch_dim)
        return world

    def _lines(self, world: World, kind: str, segs: Tensor) -> list[Landmark]:
        out = []
        for k, ((x0, y0), (x1, y1)) in enumerate(segs.tolist()):
            lm = Landmark(
                name=f"{kind}_{k}", shape=Line(length=math.hypot(x1 - x0, y1 - y0)), collide=True, color=Color.BLACK
            )
            world.add_landmark(lm)
            out.append(lm)
        return out

    def _build_places(self, walls: Tensor, n_obs: int) -> None:
        """Grids of start, goal and obstacle places; robots on one region share its grid."""
        r = self.spec.radius
        routes = self.layout.routes
        members: dict[tuple[str, Rect], list[int]] = {}
        for i in range(self.n):
            route = routes[i % len(routes)]
            members.setdefault(("spawn", route.spawn), []).append(i)
            members.setdefault(("goal", route.goal), []).append(i)
        self.places = []
        for (kind, rect), robots in members.items():
            pitch = self.cfg.goal_spacing if kind == "goal" and self.cfg.goal_spacing else 2 * r + 0.1
            centres, jitter = grid_places(rect, r, pitch, walls, self.layout.half_size)
            if len(robots) > len(centres):
                raise ValueError(
                    f"n_agents={self.n} is more than layout {self.layout.name!r} can hold: its {kind} region "
                    f"{list(rect)} fits {len(centres)} robot(s) of radius {r} m but {len(robots)} need it"
                )
            self.places.append((kind, torch.tensor(robots), centres.to(self.dev), jitter.to(self.dev)))
        self.free_places = None
        if self.cfg.start_distance is not None:  # anywhere in the arena clear of the walls
            hx, hy = self.layout.half_size
            centres, jitter = grid_places(((-hx, -hy), (hx, hy)), r, 2 * r + 0.1, walls, self.layout.half_size)
            self.free_places = (centres.to(self.dev), jitter.to(self.dev))
        self.obstacle_places = None
        if n_obs:
            rmax = float(self.obs_radius.max())
            centres, jitter = grid_places(
                self.layout.obstacles.region, rmax, 2 * rmax + 2 * r, walls, self.layout.half_size
            )
            if n_obs > len(centres):
                raise ValueError(
                    f"n_obstacles must be at most {len(centres)} for layout {self.layout.name!r}, got {n_obs}"
                )
            self.obstacle_places = (centres.to(self.dev), jitter.to(self.dev))

    def _init_state(self, b: int) -> None:
        """The per-environment episode state besides the doors' and barriers' own."""
        dev = self.dev
        self.t = torch.zeros(b, device=dev)  # s since the reset
        self.goals = torch.zeros(b, self.n, 2, device=dev)
        self.obs_pos = torch.zeros(b, len(self.obstacle_entities), 2, device=dev)
        self.time_to_goal = torch.zeros(b, self.n, device=dev)
        self.success = torch.zeros(b, dtype=torch.bool, device=dev)
        self.view: StepView | None = None

    @property
    def door_open(self) -> Tensor:
        """[B, D] whether each door is open now; short for ``doors.open``."""
        return self.doors.open

    @property
    def panels(self) -> Tensor:
        """[D, 2, 2] each door's panel when closed (m); short for ``doors.panels``."""
        return self.doors.panels

    # ------------------------------------------------------------------ reset
    def reset_world_at(self, env_index: int | None = None) -> None:
        """Start new episodes in every environment (``env_index=None``) or in one.

        The random draws come in a fixed order - robots, obstacles, doors, barriers - so a
        seed gives the same episodes whatever else changes.
        """
        idx = self._envs(env_index)[1]
        self._place_robots(env_index)
        self._place_obstacles(env_index)
        self._place_walls(env_index)
        self.doors.resample(idx)
        self.barriers.resample(idx)
        self.t[idx] = 0.0
        self.time_to_goal[idx] = 0.0
        self.success[idx] = False
        self._move_gates()
        fresh = self._measure(previous=None)
        if env_index is None or self.view is None:
            self.view = fresh
        else:  # the other environments keep their episode's view (arrivals, stall clocks)
            mask = torch.zeros(self.batch_dim, dtype=torch.bool, device=self.dev)
            mask[env_index] = True
            self.view = merge(mask, fresh, self.view)
        self._publish(rewards=False)

    def _envs(self, env_index: int | None) -> tuple[int, slice]:
        """How many environments a reset covers, and the slice of them in [B, ...] tensors."""
        if env_index is None:
            return self.batch_dim, slice(None)
        return 1, slice(env_index, env_index + 1)

    def _place_robots(self, env_index: int | None) -> None:
        """Random starts, goals (distinct places of their regions) and headings (rad)."""
        b, idx = self._envs(env_index)
        starts = torch.zeros(b, self.n, 2, device=self.dev)
        goals = torch.zeros(b, self.n, 2, device=self.dev)
        for kind, robots, centres, jitter in self.places:
            (starts if kind == "spawn" else goals)[:, robots.to(self.dev)] = _sample(centres, jitter, b, len(robots))
        if self.free_places is not None:  # after the goals, so the goals' draws stay as they were
            starts = self._starts_near(goals)
        heading = (2 * torch.rand(b, self.n, device=self.dev) - 1) * math.pi
        self.goals[idx] = goals
        for i, agent in enumerate(self.world.agents):
            self._set(agent.set_pos, starts[:, i], env_index)
            self._set(agent.set_rot, heading[:, i : i + 1], env_index)

    def _starts_near(self, goals: Tensor) -> Tensor:
        """[b, N, 2] starts (m): each robot's a distinct free place, jittered, at a distance from its
        goal in ``cfg.start_distance`` (the jittered place nearest that range when none lies in it)."""
        centres, jitter = self.free_places
        low, high = self.cfg.start_distance
        b = goals.shape[0]
        # jitter every place first, so the range holds for the position a robot actually gets
        places = centres[None] + (2 * torch.rand(b, len(centres), 2, device=self.dev) - 1) * jitter
        d = torch.cdist(goals, places)  # [b, N, P]
        outside = (low - d).clamp_min(0) + (d - high).clamp_min(0)  # m beyond the range, 0 inside
        score = torch.where(outside == 0, torch.rand_like(d), -1.0 - outside)  # random in range, else nearest
        taken = torch.zeros(b, len(centres), dtype=torch.bool, device=self.dev)
        starts = torch.zeros_like(goals)
        rows = torch.arange(b, device=self.dev)
        for i in range(self.n):  # robots one by one (not environments), so that no two share a place
            pick = score[:, i].masked_fill(taken, -math.inf).argmax(-1)
            taken[rows, pick] = True
            starts[:, i] = places[rows, pick]
        return starts

    def _place_obstacles(self, env_index: int | None) -> None:
        """Random obstacle positions, distinct places of the layout's obstacle region."""
        if self.obstacle_places is None:
            return
        b, idx = self._envs(env_index)
        self.obs_pos[idx] = _sample(*self.obstacle_places, b, len(self.obstacle_entities))
        for j, lm in enumerate(self.obstacle_entities):
            self._set(lm.set_pos, self.obs_pos[idx][:, j], env_index)

    def _place_walls(self, env_index: int | None) -> None:
        """Walls where the layout has them; doors and barriers only turned, as :meth:`_move_gates` moves them."""
        b = self._envs(env_index)[0]
        for lm, seg in zip(self.wall_entities, self.walls, strict=True):
            centre, rot = self._pose(seg)
            self._set(lm.set_pos, centre.expand(b, 2), env_index)
            self._set(lm.set_rot, rot.expand(b, 1), env_index)
        gates = [*self.doors.panels, *self.barriers.base]
        for lm, seg in zip([*self.door_entities, *self.bar_entities], gates, strict=True):
            self._set(lm.set_rot, self._pose(seg)[1].expand(b, 1), env_index)

    def place(self, pos=None, heading=None, goal=None, obstacles=None) -> None:
        """Put robots (and goals, obstacles) where you want them, in every environment.

        ``pos`` [N, 2] or [B, N, 2] (m), ``heading`` [N] or [B, N] (rad), ``goal`` like
        ``pos``, ``obstacles`` [O, 2] or [B, O, 2]. Velocities are zeroed and everything is
        re-measured as after a reset (the clock keeps running), so the next observation,
        info and step start from this placement. Meant for experiments and tests.

        >>> import mingle
        >>> env, scenario = mingle.make_world(layout="open", n_agents=2, num_envs=3)
        >>> scenario.place(pos=[[0.0, 0.0], [0.5, 0.0]], goal=[[0.0, 0.05], [1.0, 1.0]])
        >>> scenario.view.on_goal[0].tolist()  # robot 0 is 0.05 m from its goal, in every env
        [True, False]
        """

        def batched(x, *tail: int) -> Tensor:
            x = torch.as_tensor(x, dtype=torch.float32, device=self.dev)
            return x.expand(self.batch_dim, *tail).clone()

        if pos is not None:
            pos = batched(pos, self.n, 2)
        if heading is not None:
            heading = batched(heading, self.n)
        for i, agent in enumerate(self.world.agents):
            if pos is not None:
                agent.set_pos(pos[:, i], batch_index=None)
            if heading is not None:
                agent.set_rot(heading[:, i : i + 1], batch_index=None)
            agent.set_vel(torch.zeros(self.batch_dim, 2, device=self.dev), batch_index=None)
            agent.set_ang_vel(torch.zeros(self.batch_dim, 1, device=self.dev), batch_index=None)
        if goal is not None:
            self.goals = batched(goal, self.n, 2)
        if obstacles is not None:
            self.obs_pos = batched(obstacles, len(self.obstacle_entities), 2)
            for j, lm in enumerate(self.obstacle_entities):
                lm.set_pos(self.obs_pos[:, j], batch_index=None)
        self.time_to_goal = torch.where(self.view.arrived, self.time_to_goal, self.t[:, None])
        self._move_gates()
        self.view = self._measure(previous=None)
        self._publish(rewards=False)

    def scale_terms(self, names, factor: float) -> None:
        """Set the weights of reward terms ``names`` to ``factor`` times their configured value
        (training's penalty warm-up uses it); ``factor=1`` restores them."""
        unknown = sorted(set(names) - set(self._base_weights))
        if unknown:
            raise ValueError(f"scale_terms: unknown reward term(s) {unknown}; terms: {sorted(self._base_weights)}")
        for name in names:
            self.weights[name] = self._base_weights[name] * factor

    @staticmethod
    def _set(setter, value: Tensor, env_index: int | None) -> None:
        setter(value if env_index is None else value[0], batch_index=env_index)

    @staticmethod
    def _pose(seg: Tensor) -> tuple[Tensor, Tensor]:
        """Centre [2] and angle [1] (rad) of a segment [2, 2], as VMAS places a ``Line``."""
        delta = seg[1] - seg[0]
        return seg.mean(0), torch.atan2(delta[1], delta[0]).view(1)

    # ------------------------------------------------------------------ stepping
    def process_action(self, agent: Agent) -> None:
        """With ``safety_filter``, cap each robot's commanded speed from its own last scan."""
        if not self.cfg.safety_filter:
            return
        i = self._index[agent.name]
        if i == 0:  # one batched computation per step, for all robots
            ahead, behind = free_distance(self.view.lidar, self._beams, self.spec.radius, self.cfg.safety_margin)
            self._free = ahead, behind
            self._cut = torch.zeros_like(ahead)  # what the filter refuses, robot by robot
        ahead, behind = self._free
        u = agent.action.u
        limited = limit_speed(u[:, 0], ahead[:, i], behind[:, i], self.cfg.safety_margin, self.cfg.safety_gain)
        self._cut[:, i] = (u[:, 0] - limited).abs()
        agent.action.u = torch.stack((limited, u[:, 1]), -1)

    def post_step(self) -> None:
        self.t += self.cfg.dt
        self._move_gates()
        self.view = self._measure(previous=self.view)
        self._publish(rewards=True)

    def _move_gates(self) -> None:
        """Doors and barriers at time ``t``; VMAS then collides robots with them."""
        if len(self.doors):
            # with door_hold a door stays open while a robot's body is within its doorway
            reach = self.spec.radius + CLEARANCE
            held = self.doors.occupied(self._robot_pos(), reach) if self.cfg.door_hold else None
            self.doors.set_time(self.t, held)
            # VMAS keeps the tensor it is given as the body's state: give each body its own
            for lm, pos in zip(self.door_entities, self.doors.positions().unbind(1), strict=True):
                lm.set_pos(pos.clone(), batch_index=None)
        if len(self.barriers):
            self.barriers.set_time(self.t)
            for lm, pos in zip(self.bar_entities, self.barriers.positions().unbind(1), strict=True):
                lm.set_pos(pos.clone(), batch_index=None)

    def _robot_pos(self) -> Tensor:
        return torch.stack([a.state.pos for a in self.world.agents], 1)

    def segments(self) -> tuple[Tensor, Tensor, Tensor, int]:
        """All segments now, [B, S, 2] ends ``a`` and ``b``, a validity mask [B, S], and the
        number of leading static walls (the rest are doors, then barriers)."""
        b, s0 = self.batch_dim, len(self.walls)
        parts = [self.doors.segments(), self.barriers.segments()]
        a = torch.cat([self.walls[None, :, 0].expand(b, -1, -1), *(p[0] for p in parts)], 1)
        e = torch.cat([self.walls[None, :, 1].expand(b, -1, -1), *(p[1] for p in parts)], 1)
        walls = torch.ones(b, s0, dtype=torch.bool, device=self.dev)
        return a, e, torch.cat([walls, *(p[2] for p in parts)], 1), s0

    def _measure(self, previous: StepView | None) -> StepView:
        """Sense and measure everything for all environments and robots at once."""
        cfg, r, agents = self.cfg, self.spec.radius, self.world.agents
        pos = self._robot_pos()
        heading = torch.cat([a.state.rot for a in agents], 1)
        vel = torch.stack([a.state.vel for a in agents], 1)
        turn_rate = torch.cat([a.state.ang_vel for a in agents], 1)
        # VMAS's velocity is the step's chord, which points along the heading half a step ago
        mid = heading - 0.5 * cfg.dt * turn_rate
        speed = vel[..., 0] * mid.cos() + vel[..., 1] * mid.sin()

        seg_a, seg_b, seg_valid, s0 = self.segments()
        circles = torch.cat([self.obs_pos, pos], 1)
        radii = torch.cat([self.obs_radius, torch.full((self.n,), r, device=self.dev)])
        o = self.obs_pos.shape[1]
        circle_valid = torch.ones(self.batch_dim, self.n, o + self.n, dtype=torch.bool, device=self.dev)
        circle_valid[:, :, o:] = ~self._eye
        true_ranges = cast(self.lidar, pos, heading, seg_a, seg_b, seg_valid, circles, radii, circle_valid)
        lidar = corrupt(self.lidar, true_ranges, self._occluded)

        # surface-to-surface gaps (m); a negative gap is a contact
        seg_gap = point_segment_distance(pos, seg_a, seg_b).masked_fill(~seg_valid.unsqueeze(1), float("inf")) - r
        obs_gap = torch.linalg.vector_norm(pos.unsqueeze(2) - self.obs_pos.unsqueeze(1), dim=-1) - r - self.obs_radius
        agent_gap = torch.cdist(pos, pos).masked_fill(self._eye, float("inf")) - 2 * r
        contact_wall = (seg_gap[..., :s0] < 0).any(-1)
        contact_obstacle = (seg_gap[..., s0:] < 0).any(-1) | (obs_gap < 0).any(-1)
        contact_agent = (agent_gap < 0).any(-1)
        clearance = torch.cat([seg_gap, obs_gap, agent_gap], -1).amin(-1)

        dist = torch.linalg.vector_norm(self.goals - pos, dim=-1)
        on_goal = dist < cfg.goal_radius
        min_progress = cfg.idle_speed * cfg.dt
        if previous is None:
            prev_dist, arrived, newly = dist, on_goal, torch.zeros_like(on_goal)
            stalled = torch.zeros_like(dist)
            window = dist.unsqueeze(-1).expand(*dist.shape, cfg.deadlock_steps + 1).clone()
        else:
            prev_dist = previous.dist
            newly = on_goal & ~previous.arrived
            arrived = previous.arrived | on_goal
            stalled = stall_clock(previous.stalled_s, prev_dist - dist, on_goal, cfg.dt, min_progress)
            window = torch.cat([previous.dist_window[..., 1:], dist.unsqueeze(-1)], -1)
        terminal = on_goal.all(-1) & cfg.terminate_on_success
        time_left = (1.0 - self.t / self.horizon_s).clamp(0.0, 1.0)
        front = true_ranges[..., self._front].amin(-1)
        return StepView(
            t=self.t.clone(),
            pos=pos,
            heading=heading,
            speed=speed,
            turn_rate=turn_rate,
            goal=self.goals.clone(),
            dist=dist,
            prev_dist=prev_dist,
            lidar=lidar,
            front_range=front,
            on_goal=on_goal,
            arrived=arrived,
            newly_arrived=newly,
            contact_agent=contact_agent,
            contact_wall=contact_wall,
            contact_obstacle=contact_obstacle,
            clearance=clearance,
            neighbour_gap=agent_gap.amin(-1),
            stalled_s=stalled,
            dist_window=window,
            time_left=time_left,
            terminal=terminal,
            idle=idle_flags(speed, turn_rate, on_goal, cfg.idle_speed, cfg.idle_turn_rate),
            blocked=blocked_flags(front, prev_dist - dist, on_goal, cfg.blocked_distance, min_progress),
            dt=cfg.dt,
            safety_margin=cfg.safety_margin,
            max_speed=self.spec.max_linear,
            deadlock_s=cfg.deadlock_s,
            min_net_progress=cfg.idle_speed * cfg.deadlock_s,
            gamma=cfg.gamma,
            spacing=cfg.spacing,
            radius=r,
            filter_cut=self._cut if previous is not None and cfg.safety_filter else torch.zeros_like(dist),
        )

    def _publish(self, rewards: bool) -> None:
        """Turn the current view into observations, rewards, the global state and infos."""
        v = self.view
        self.time_to_goal = torch.where(v.arrived & (v.newly_arrived.logical_not()), self.time_to_goal, v.t[:, None])
        self.success = self.success | v.on_goal.all(-1)
        if rewards:
            terms = weighted_terms(v, self.weights, self.extra_terms)
        else:
            terms = {k: torch.zeros_like(v.dist) for k in self.weights}
        self.reward_terms = terms
        reward = sum(terms.values())
        if self.cfg.team_reward:  # one objective for the team: every robot gets the mean
            reward = reward.mean(-1, keepdim=True).expand_as(reward).clone()
        self._reward = reward
        self._obs = self._observations(v)
        self._state = self._global_state(v)
        self.metrics = step_metrics(v, {"time_to_goal": self.time_to_goal, "success": self.success})

    def observation_parts(self) -> list[Part]:
        """The observation's spec, in order: each robot's own view, in its own frame."""
        if getattr(self, "_obs_parts", None) is None:  # built once: it depends on the options only
            self._obs_parts = self._build_observation_parts()
        return list(self._obs_parts)

    def _build_observation_parts(self) -> list[Part]:
        parts = [Part("lidar", self.lidar.n_rays), Part("goal_distance", 1), Part("goal_bearing_cos_sin", 2)]
        parts += [Part("speed", 1), Part("turn_rate", 1), Part("neighbour_offset", 2), Part("neighbour_seen", 1)]
        if self.cfg.neighbour_motion:
            parts += [Part("neighbour_heading_cos_sin", 2), Part("neighbour_speed", 1), Part("neighbour_on_goal", 1)]
        if self.cfg.door_beacon:
            parts += [Part("door_offset", 2), Part("door_open", 1), Part("door_switch_in", 1)]
        if self.cfg.time_in_obs:
            parts.append(Part("time_left", 1))
        return parts

    def observation_layout(self) -> dict[str, slice]:
        """Where each quantity sits in a robot's observation vector."""
        return slices(self.observation_parts())

    def _observations(self, v: StepView) -> Tensor:
        """Each robot's own view, [B, N, obs_dim]; see :meth:`observation_parts`."""
        cos, sin = v.heading.cos(), v.heading.sin()

        def to_body(d: Tensor) -> Tensor:  # world-frame offsets [..., 2] -> robot frame
            c, s = cos.view(*cos.shape, *([1] * (d.dim() - 3))), sin.view(*sin.shape, *([1] * (d.dim() - 3)))
            return torch.stack((c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]), -1)

        goal = to_body(v.goal - v.pos)
        bearing = torch.atan2(goal[..., 1], goal[..., 0])
        values = {"lidar": v.lidar, "goal_distance": v.dist[..., None]}
        values["goal_bearing_cos_sin"] = torch.stack((bearing.cos(), bearing.sin()), -1)
        values.update(speed=v.speed[..., None], turn_rate=v.turn_rate[..., None])
        if self.n > 1:  # alone, the neighbour's parts stay zero
            rel = v.pos.unsqueeze(1) - v.pos.unsqueeze(2)  # [B, N, N, 2]: j relative to i
            d = torch.linalg.vector_norm(rel, dim=-1).masked_fill(self._eye, float("inf"))
            nearest, j = d.min(-1)
            seen = nearest <= self.cfg.neighbour_range
            offset = torch.gather(rel, 2, j[..., None, None].expand(-1, -1, 1, 2)).squeeze(2)
            values.update(neighbour_offset=to_body(offset) * seen[..., None], neighbour_seen=seen[..., None].float())
            if self.cfg.neighbour_motion:  # what the nearest robot broadcasts, zero when out of range
                turn = torch.gather(v.heading, 1, j) - v.heading  # its heading relative to mine (rad)
                mask = seen[..., None].float()
                values["neighbour_heading_cos_sin"] = torch.stack((turn.cos(), turn.sin()), -1) * mask
                values["neighbour_speed"] = torch.gather(v.speed, 1, j)[..., None] * mask
                values["neighbour_on_goal"] = torch.gather(v.on_goal.float(), 1, j)[..., None] * mask
        if self.cfg.door_beacon and len(self.doors):  # without doors the beacon's parts stay zero
            centres = self.doors.centres()  # [D, 2]
            rel = centres[None, None] - v.pos.unsqueeze(2)  # [B, N, D, 2]
            k = torch.linalg.vector_norm(rel, dim=-1).argmin(-1)  # [B, N]
            off = torch.gather(rel, 2, k[..., None, None].expand(-1, -1, 1, 2)).squeeze(2)
            values["door_offset"] = to_body(off)
            values["door_open"] = torch.gather(self.doors.open.float(), 1, k)[..., None]
            values["door_switch_in"] = torch.gather(self.doors.switch_in, 1, k).clamp_min(0.0)[..., None]
        values["time_left"] = v.time_left[:, None, None].expand(-1, self.n, 1)
        return assemble(self._obs_parts or self.observation_parts(), values, tuple(v.dist.shape))

    def state_parts(self) -> list[Part]:
        """The global state's spec, in order, each part a set of entities of one kind."""
        if getattr(self, "_state_parts", None) is None:  # built once: it depends on the world only
            self._state_parts = self._build_state_parts()
        return list(self._state_parts)

    def _build_state_parts(self) -> list[Part]:
        parts = [
            Part("robots", 8, self.n, "robot"),  # x, y (m), cos, sin of heading, speed (m/s), turn rate, goal x, y
            Part("door_open", 1, len(self.doors), "door"),
            Part("barrier_offset", 1, len(self.barriers), "barrier"),  # m along its axis
            Part("obstacles", 2, len(self.obstacle_entities), "obstacle"),  # x, y (m)
        ]
        if self.cfg.time_in_state:
            parts.append(Part("time_left", 1, 1, "time"))
        return parts

    def state_layout(self) -> dict[str, slice]:
        """Where each part sits in the global state vector."""
        return slices(self.state_parts())

    def _global_state(self, v: StepView) -> Tensor:
        """Everything a centralised critic may use, [B, state_dim]; see :meth:`state_parts`."""
        robots = torch.cat([v.pos, v.heading.cos()[..., None], v.heading.sin()[..., None]], -1)
        robots = torch.cat([robots, v.speed[..., None], v.turn_rate[..., None], v.goal], -1)
        values = {"robots": robots, "door_open": self.doors.open.float(), "barrier_offset": self.barriers.offset}
        values.update(obstacles=self.obs_pos, time_left=v.time_left[:, None])
        return assemble(self._state_parts or self.state_parts(), values, (self.batch_dim,))

    # ------------------------------------------------------------------ VMAS interface
    def observation(self, agent: Agent) -> Tensor:
        return self._obs[:, self._index[agent.name]]

    def reward(self, agent: Agent) -> Tensor:
        return self._reward[:, self._index[agent.name]]

    def done(self) -> Tensor:
        if self.cfg.terminate_on_success:
            return self.success.clone()
        return torch.zeros(self.batch_dim, dtype=torch.bool, device=self.dev)

    def info(self, agent: Agent) -> dict[str, Tensor]:
        i = self._index[agent.name]
        out = {k: x[:, i] for k, x in self.metrics.items()}
        out.update({f"reward_{k}": x[:, i] for k, x in self.reward_terms.items()})
        out["state"] = self._state
        return out
