"""Headless pictures and GIFs of the Mingle world (no OpenGL; VMAS's own ``render()`` needs it).

    frame = render_frame(env)                                  # [H, W, 3] uint8 of env 0 now
    td = render_rollout(env, policy, steps=100, path="runs/eval.gif")
    td = render_gallery(env, policy, env_indices=[0, 3], path="runs/pair.gif")  # side by side

Drawing uses a private matplotlib ``Figure`` on the Agg canvas, never pyplot, so it works on
servers and Colab and leaves alone any interactive backend the user has chosen.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import torch
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import LineCollection
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.patches import Circle
from PIL import Image
from tensordict import TensorDictBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from .env import scenario_of
from .files import atomic_path
from .world.scenario import MingleScenario

COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"]  # robot k
_WALL, _DOOR, _BARRIER, _OBSTACLE, _CONTACT = "#333333", "#b8860b", "#6a3d9a", "#999999", "#ff0000"


def _np(x: torch.Tensor) -> np.ndarray:
    return x.detach().cpu().numpy()


class Renderer:
    """Draws environment ``env_index`` of a scenario; one figure is reused for every frame.

    Building a figure costs far more than redrawing one, so all artists are made once here
    and :meth:`frame` only moves them. The picture keeps the arena's shape within 5 x 4
    inches at ``dpi`` (400 x 282 pixels for ``doors`` at 80 dpi), so GIFs stay small.
    """

    def __init__(
        self, scenario: MingleScenario, env_index: int = 0, show_lidar: bool = True, dpi: int = 80, label: str = ""
    ) -> None:
        _check_index(env_index, scenario.batch_dim)
        self.sc, self.i, self.show_lidar, self.label = scenario, env_index, show_lidar, label
        hx, hy = scenario.layout.half_size
        w, h = 2 * hx + 0.2, 2 * hy + 0.2  # m: the arena and a 0.1 m margin, so boundary walls show whole
        scale = min(5.0 / w, 3.7 / h)  # inches per metre: fit 5 x 3.7 in without distorting the arena
        self.fig = Figure(figsize=(w * scale, h * scale + 0.3), dpi=dpi)  # + 0.3 in for the title
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.fig.add_axes((0, 0, 1, h * scale / (h * scale + 0.3)))
        ax.set_xlim(-w / 2, w / 2)
        ax.set_ylim(-h / 2, h / 2)
        ax.set_axis_off()
        self.title = self.fig.text(0.5, 1 - 0.15 / (h * scale + 0.3), "", ha="center", va="center", fontsize=10)

        n, r, k = scenario.n, scenario.spec.radius, scenario.lidar.n_rays
        self.colours = [COLOURS[j % len(COLOURS)] for j in range(n)]
        # Static walls never move, so they are drawn once; doors and barriers change every frame.
        ax.add_collection(LineCollection(_np(scenario.walls), colors=_WALL, linewidths=4, capstyle="round", zorder=2))
        self.doors_closed = ax.add_collection(LineCollection([], colors=_DOOR, linewidths=4, zorder=2))
        self.doors_open = ax.add_collection(LineCollection([], colors=_DOOR, linewidths=1.5, linestyles="--", zorder=2))
        self.doors_open.set_alpha(0.5)
        self.barriers = ax.add_collection(LineCollection([], colors=_BARRIER, linewidths=4, zorder=2))
        self.obstacles = [
            ax.add_patch(Circle((0, 0), float(q), color=_OBSTACLE, zorder=2)) for q in _np(scenario.obs_radius)
        ]
        self.beam_colours = np.repeat(self.colours, k)  # beam j of robot i is at i * k + j
        self.beams = ax.add_collection(LineCollection([], colors=self.beam_colours, linewidths=0.6, zorder=1))
        self.beams.set_alpha(0.35)
        self.hits = ax.scatter(np.empty(0), np.empty(0), s=4, zorder=1)
        g = scenario.cfg.goal_radius
        self.goals = [ax.add_patch(Circle((0, 0), g, ec=c, fc="none", lw=1.2, zorder=3)) for c in self.colours]
        # A robot on its goal hides the ring (goal_radius < robot radius), so it gets a halo instead.
        self.halos = [ax.add_patch(Circle((0, 0), 1.7 * r, fc=c, alpha=0.35, lw=0, zorder=3)) for c in self.colours]
        # Crosses go above the robots, so a goal stays visible while another robot covers it.
        self.crosses = ax.scatter(np.zeros(n), np.zeros(n), marker="x", s=25, c=self.colours, linewidths=1.2, zorder=6)
        self.bodies = [ax.add_patch(Circle((0, 0), r, fc=c, ec=c, lw=1, zorder=4)) for c in self.colours]
        self.headings = ax.add_collection(LineCollection([], colors="white", linewidths=1.5, zorder=5))

    def frame(self) -> np.ndarray:
        """The current state as an RGB image, uint8 [H, W, 3]."""
        sc, i, v = self.sc, self.i, self.sc.view
        if v is None:
            raise RuntimeError("the scenario has not been reset yet; reset the environment before rendering")
        pos, heading, goal, on_goal = _np(v.pos[i]), _np(v.heading[i]), _np(v.goal[i]), _np(v.on_goal[i])
        contact = _np(v.contact_agent[i] | v.contact_wall[i] | v.contact_obstacle[i])

        a, b, _, s0 = sc.segments()
        d = len(sc.panels)
        segs = np.stack([_np(a[i]), _np(b[i])], 1)  # [S, 2 ends, 2] m: walls, then doors, then barriers
        is_open = _np(sc.door_open[i]).astype(bool)
        self.doors_closed.set_segments(segs[s0 : s0 + d][~is_open])
        self.doors_open.set_segments(segs[s0 : s0 + d][is_open])  # faint, so students still see the doorway
        self.barriers.set_segments(segs[s0 + d :])
        for patch, centre in zip(self.obstacles, _np(sc.obs_pos[i]), strict=True):
            patch.set_center(centre)

        facing = np.stack([np.cos(heading), np.sin(heading)], -1)
        self.headings.set_segments(np.stack([pos, pos + sc.spec.radius * facing], 1))
        for j, (body, ring, halo) in enumerate(zip(self.bodies, self.goals, self.halos, strict=True)):
            body.set_center(pos[j])
            body.set_edgecolor(_CONTACT if contact[j] else self.colours[j])  # red rim: touching anything
            body.set_linewidth(2.5 if contact[j] else 1)
            ring.set_center(goal[j])
            halo.set_center(goal[j])
            halo.set_visible(bool(on_goal[j]))
        self.crosses.set_offsets(goal)

        if self.show_lidar:
            # Beams end at the range the robot reads, so noise and dropout show as the policy senses them.
            ranges = _np(v.lidar[i])  # [N, K] m
            angles = heading[:, None] + _np(sc.lidar.beam_angles())[None]
            ends = pos[:, None] + ranges[..., None] * np.stack([np.cos(angles), np.sin(angles)], -1)
            self.beams.set_segments(np.stack([np.broadcast_to(pos[:, None], ends.shape), ends], 2).reshape(-1, 2, 2))
            hit = ranges < sc.lidar.max_range  # a beam reading max range saw nothing: no dot
            self.hits.set_offsets(ends[hit])
            self.hits.set_color(self.beam_colours[hit.reshape(-1)])

        name = self.label or sc.layout.name  # a gallery names its tiles; otherwise the layout
        self.title.set_text(f"{name}   t = {float(v.t[i]):.1f} s   on goal {int(on_goal.sum())}/{sc.n}")
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()

    def close(self) -> None:
        """Drop the figure's artists (no pyplot, so nothing global holds on to the figure)."""
        self.fig.clear()


def _check_index(env_index: int, num_envs: int) -> None:
    if isinstance(env_index, bool) or not isinstance(env_index, int) or not 0 <= env_index < num_envs:
        raise ValueError(f"env_index must be an integer in 0..{num_envs - 1}, got {env_index!r}")


def render_frame(env, env_index: int = 0, **kw) -> np.ndarray:
    """One RGB image, uint8 [H, W, 3], of environment ``env_index`` of a TorchRL or VMAS env now.

    ``kw`` go to :class:`Renderer` (``show_lidar``, ``dpi``). For many frames keep one
    :class:`Renderer` instead: this builds a figure on every call.
    """
    renderer = Renderer(scenario_of(env), env_index=env_index, **kw)
    try:
        return renderer.frame()
    finally:
        renderer.close()


def render_rollout(
    env,
    policy: Callable[[TensorDictBase], TensorDictBase] | None = None,
    steps: int | None = None,
    path: str | os.PathLike = "rollout.gif",
    env_index: int = 0,
    fps: float = 10,
    show_lidar: bool = True,
) -> TensorDictBase:
    """Roll out the TorchRL ``env`` from a reset, save environment ``env_index`` as a GIF, return the rollout.

    Args:
        env: a TorchRL env of the Mingle world (e.g. from :func:`mingle.make_env`).
        policy: maps a TensorDict to one with ``("agents", "action")``; ``None`` acts at random.
            Set its exploration mode yourself (e.g. ``set_exploration_type(ExplorationType.DETERMINISTIC)``).
        steps: steps of ``dt`` to run; ``None`` means the env's ``max_steps`` (one whole episode).
        path: the GIF to write; parent folders are created and the file is replaced atomically.
        env_index: which of the batched environments to draw, ``0..num_envs - 1``.
        fps: frames per second of the GIF (10 plays the world in real time at dt = 0.1 s).
        show_lidar: draw the LiDAR beams (they are most of the file size).

    Returns:
        The rollout, batch [num_envs, steps], so metrics can come from the very episodes shown.
        The GIF has ``steps + 1`` frames: the reset state, then one per step. Environments that
        end early are reset and carry on, so every environment runs all ``steps``.
    """
    scenario = scenario_of(env)
    steps = _steps_or_horizon(env, steps)
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps must be a positive number of frames per second (> 0), got {fps!r}")
    _check_index(env_index, scenario.batch_dim)

    rollout, (frames,) = _record(env, policy, steps, [Renderer(scenario, env_index=env_index, show_lidar=show_lidar)])
    _save_gif(frames, Path(path), fps)
    return rollout


def _steps_or_horizon(env, steps: int | None) -> int:
    scenario = scenario_of(env)
    if steps is None:
        steps = scenario.cfg.horizon
    if isinstance(steps, bool) or not isinstance(steps, int) or steps < 1:
        raise ValueError(f"steps must be a positive integer (1 or more steps of {scenario.cfg.dt} s), got {steps!r}")
    return steps


def _record(env, policy, steps: int, renderers: list[Renderer]) -> tuple[TensorDictBase, list[list[np.ndarray]]]:
    """Roll out ``env`` from a reset for ``steps`` steps; every renderer draws every state (then closes)."""
    frames: list[list[np.ndarray]] = [[] for _ in renderers]

    def draw(*_) -> None:
        for renderer, out in zip(renderers, frames, strict=True):
            out.append(renderer.frame())

    try:
        with torch.no_grad():  # nothing here is trained: keep no autograd graph of the whole rollout
            td = env.reset()  # reset here rather than inside rollout, so the first state is drawn too
            draw()
            rollout = env.rollout(
                max_steps=steps,
                policy=policy,
                callback=draw,
                auto_reset=False,
                tensordict=td,
                break_when_any_done=False,
            )
        draw()  # TorchRL calls the callback after every step but the last
    finally:
        for renderer in renderers:
            renderer.close()
    return rollout, frames


def render_gallery(
    env,
    policy: Callable[[TensorDictBase], TensorDictBase] | None = None,
    env_indices: Sequence[int] = (0,),
    steps: int | None = None,
    path: str | os.PathLike = "gallery.gif",
    seed: int | None = None,
    labels: Sequence[str] | None = None,
    columns: int | None = None,
    fps: float = 10,
    show_lidar: bool = False,
    deterministic: bool = True,
    dpi: int = 60,
) -> TensorDictBase:
    """Roll out every environment of ``env`` once and save the chosen ones side by side as one GIF.

    All environments run (batched, as ever); only ``env_indices`` are drawn, each in its own
    tile, row by row, ``columns`` tiles per row (default: all in one row). ``labels`` title
    the tiles (e.g. ``"success"``, ``"deadlock"``). With ``seed``, the env (and torch) are
    reseeded first exactly as :func:`mingle.evaluate` seeds its first round, so the gallery
    replays the episodes that ``mingle.evaluate_episodes(policy, env, n_episodes=num_envs,
    seed=seed)`` measured (on CPU), and the episodes to show can be picked by their metrics.
    Actions are the policy's mode (``deterministic=True``) or samples, as in evaluation.
    ``steps``, ``fps`` and ``show_lidar`` are as in :func:`render_rollout`; ``dpi`` sets the
    tile size (60: 300 x 212 pixels for ``doors``). Returns the rollout [num_envs, steps].
    """
    scenario = scenario_of(env)
    steps = _steps_or_horizon(env, steps)
    indices = list(env_indices)
    if not indices or len(set(indices)) != len(indices):
        raise ValueError(f"env_indices must be a non-empty list of distinct environment indices, got {env_indices!r}")
    for i in indices:
        _check_index(i, scenario.batch_dim)
    names = [""] * len(indices) if labels is None else [str(x) for x in labels]
    if len(names) != len(indices):
        raise ValueError(f"labels must have one entry per env index ({len(indices)}), got {len(names)}")
    columns = len(indices) if columns is None else columns
    if isinstance(columns, bool) or not isinstance(columns, int) or not 1 <= columns <= len(indices):
        raise ValueError(f"columns must be an integer in 1..{len(indices)}, got {columns!r}")
    if isinstance(fps, bool) or not isinstance(fps, (int, float)) or not math.isfinite(fps) or fps <= 0:
        raise ValueError(f"fps must be a positive number of frames per second (> 0), got {fps!r}")
    if isinstance(dpi, bool) or not isinstance(dpi, int) or not 20 <= dpi <= 300:
        raise ValueError(f"dpi must be an integer in 20..300, got {dpi!r}")
    if seed is not None:
        torch.manual_seed(seed)  # as evaluate does for its first round: the policy's samples
        env.set_seed(seed)
    renderers = [
        Renderer(scenario, i, show_lidar=show_lidar, dpi=dpi, label=x) for i, x in zip(indices, names, strict=True)
    ]
    mode = ExplorationType.DETERMINISTIC if deterministic else ExplorationType.RANDOM
    with set_exploration_type(mode):
        rollout, tiles = _record(env, policy, steps, renderers)
    _save_gif([_tile([t[k] for t in tiles], columns) for k in range(len(tiles[0]))], Path(path), fps)
    return rollout


def _tile(images: list[np.ndarray], columns: int, gap: int = 6) -> np.ndarray:
    """Images of one size [H, W, 3] in a grid, ``columns`` per row, ``gap`` white pixels apart."""
    h, w, _ = images[0].shape
    rows = math.ceil(len(images) / columns)
    out = np.full((rows * h + (rows - 1) * gap, columns * w + (columns - 1) * gap, 3), 255, dtype=np.uint8)
    for k, image in enumerate(images):
        r, c = divmod(k, columns)
        out[r * (h + gap) : r * (h + gap) + h, c * (w + gap) : c * (w + gap) + w] = image
    return out


def _palette() -> Image.Image:
    """One fixed palette for every frame: the colours drawn, and their blends with white.

    Antialiased edges and faint beams are such blends; a fixed palette keeps each robot's
    colour exact in every frame and GIF, which a per-file adaptive one does not promise.
    """
    solid = [np.array(to_rgb(c)) for c in [*COLOURS, _WALL, _DOOR, _BARRIER, _OBSTACLE, _CONTACT, "#000000"]]
    colours = [np.ones(3)] + [1 - a * (1 - c) for c in solid for a in (0.35, 0.7, 1.0)]
    values = (np.array(colours) * 255).round().astype(np.uint8).reshape(-1).tolist()
    palette = Image.new("P", (1, 1))
    palette.putpalette(values + [255] * (768 - len(values)))
    return palette


def _save_gif(frames: list[np.ndarray], path: Path, fps: float) -> None:
    """Write ``frames`` as a looping GIF, via a temporary file in the same folder (:func:`mingle.files.atomic_path`)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    palette = _palette()
    images = [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in frames]
    with atomic_path(path, suffix=".gif") as tmp:
        images[0].save(tmp, format="GIF", save_all=True, append_images=images[1:], duration=1000 / fps, loop=0)
