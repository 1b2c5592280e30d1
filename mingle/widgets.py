"""An interactive explorer of the Mingle world, with a static picture where no widgets can run.

    from mingle.widgets import explorer
    explorer()                      # as a cell's last line: sliders, Step / Reset, a live frame

One environment is driven by the scripted :func:`mingle.go_to_goal` team. Changing the layout,
the number of robots, the door period, the LiDAR noise or the seed rebuilds the world; Step
advances it a few control periods, Reset starts the episode again from the same seed.

Where widgets make no sense (``ipywidgets`` missing, the environment variable ``MINGLE_STATIC``
set, or fast mode, as in continuous integration and the built book) the explorer shows a single
rendered frame and a short note instead.
"""

from __future__ import annotations

import io
import os
from typing import Any

import numpy as np
import torch
from PIL import Image

from .env import make_env, scenario_of
from .notebook import fast_mode
from .policies import go_to_goal
from .render import Renderer
from .world.layouts import list_layouts

STATIC_ENV = "MINGLE_STATIC"
MAX_ROBOTS = 8  # the renderer has 8 distinct robot colours


def _static_requested() -> bool:
    return os.environ.get(STATIC_ENV, "").strip().lower() not in ("", "0", "false", "no")


def _has_ipywidgets() -> bool:
    try:
        import ipywidgets  # noqa: F401
    except ImportError:
        return False
    return True


def use_widgets() -> bool:
    """True when a live explorer makes sense: ``ipywidgets`` imports, ``MINGLE_STATIC`` is unset
    and fast mode is off."""
    return not _static_requested() and not fast_mode() and _has_ipywidgets()


class Explorer:
    """One environment of the Mingle world, driven by the scripted team and drawn on demand.

    Attributes:
        settings: the world options in use (``layout``, ``n_agents``, ``door_period``,
            ``lidar_noise_std``, ``seed``).
        widget: the ipywidgets tree, or ``None`` for a static explorer.
        controls: the widgets by name (``"layout"``, ``"n_agents"``, ``"door_period"``,
            ``"lidar_noise_std"``, ``"seed"``, ``"step"``, ``"reset"``, ``"image"``, ``"status"``).
    """

    def __init__(
        self,
        layout: str = "doors",
        n_agents: int = 4,
        door_period: tuple[float, float] = (6.0, 10.0),
        lidar_noise_std: float = 0.0,
        seed: int = 0,
        steps_per_click: int = 5,
        show_lidar: bool = True,
    ) -> None:
        if steps_per_click < 1:
            raise ValueError(f"steps_per_click must be >= 1, got {steps_per_click}")
        self.settings: dict[str, Any] = {}
        self.steps_per_click, self.show_lidar = steps_per_click, show_lidar
        self.widget: Any = None
        self.controls: dict[str, Any] = {}
        self.renderer: Renderer | None = None
        self.rebuild(
            layout=layout,
            n_agents=n_agents,
            door_period=tuple(door_period),
            lidar_noise_std=lidar_noise_std,
            seed=seed,
        )

    # ------------------------------------------------------------------ the world
    def rebuild(self, **changes: Any) -> None:
        """Build the world with ``changes`` to the settings and reset it.

        A bad option raises ``ValueError`` and leaves the current world as it was.
        """
        settings = {**self.settings, **changes}
        env = make_env(num_envs=1, **settings)
        self.settings, self.env, self.policy = settings, env, go_to_goal(env)
        if self.renderer is not None:
            self.renderer.close()
        self.renderer = Renderer(scenario_of(env), show_lidar=self.show_lidar)
        self.td = env.reset()

    def reset(self) -> None:
        """Start again from the same seed (the same starts, goals and door timings)."""
        self.rebuild()

    def step(self, steps: int | None = None) -> None:
        """Advance ``steps`` control periods (default ``steps_per_click``); a finished episode restarts."""
        with torch.no_grad():
            for _ in range(self.steps_per_click if steps is None else steps):
                _, self.td = self.env.step_and_maybe_reset(self.policy(self.td))

    @property
    def time(self) -> float:
        """Time since the episode began (s)."""
        return float(scenario_of(self.env).t[0])

    def frame(self) -> np.ndarray:
        """The world now, an RGB image uint8 [H, W, 3]."""
        return self.renderer.frame()

    def png(self) -> bytes:
        """The world now as PNG bytes."""
        buffer = io.BytesIO()
        Image.fromarray(self.frame()).save(buffer, format="PNG")
        return buffer.getvalue()

    # ------------------------------------------------------------------ the widgets
    def build_widget(self) -> Any:
        """Make the ipywidgets tree (stored in :attr:`widget`) and return it."""
        import ipywidgets as w

        s = self.settings
        c = self.controls
        c["layout"] = w.Dropdown(options=list_layouts(), value=s["layout"], description="layout")
        c["n_agents"] = w.IntSlider(value=s["n_agents"], min=1, max=MAX_ROBOTS, description="robots")
        c["door_period"] = w.FloatRangeSlider(
            value=s["door_period"], min=1.0, max=20.0, step=0.5, description="door period (s)"
        )
        c["lidar_noise_std"] = w.FloatSlider(
            value=s["lidar_noise_std"], min=0.0, max=0.1, step=0.005, readout_format=".3f", description="LiDAR σ (m)"
        )
        c["seed"] = w.IntSlider(value=s["seed"], min=0, max=99, description="seed")
        c["step"] = w.Button(description=f"Step ×{self.steps_per_click}", icon="play")
        c["reset"] = w.Button(description="Reset", icon="undo")
        c["image"] = w.Image(format="png")
        c["status"] = w.Label()

        for name in ("layout", "n_agents", "door_period", "lidar_noise_std", "seed"):
            c[name].style.description_width = "110px"
            c[name].observe(lambda change, name=name: self._changed(name, change["new"]), names="value")
        c["step"].on_click(lambda _: self._act(self.step))
        c["reset"].on_click(lambda _: self._act(self.reset))

        panel = w.VBox(
            [c[k] for k in ("layout", "n_agents", "door_period", "lidar_noise_std", "seed")]
            + [w.HBox([c["step"], c["reset"]]), c["status"]]
        )
        self.widget = w.HBox([c["image"], panel])
        self._refresh()
        return self.widget

    def _changed(self, name: str, value: Any) -> None:
        value = tuple(value) if name == "door_period" else value
        self._act(lambda: self.rebuild(**{name: value}))

    def _act(self, action: Any) -> None:
        try:
            action()
        except ValueError as err:  # e.g. more robots than a layout holds: say so, keep the old world
            self.controls["status"].value = f"not changed: {err}"
            return
        self._refresh()

    def _refresh(self) -> None:
        self.controls["image"].value = self.png()
        self.controls["status"].value = f"t = {self.time:.1f} s   (scripted go-to-goal team)"

    # ------------------------------------------------------------------ display
    def show(self) -> None:
        """Display the widgets, or (static explorer) one frame and a note on how to get the widgets."""
        from IPython.display import Image as ImageOutput
        from IPython.display import Markdown, display

        if self.widget is not None:
            display(self.widget)
            return
        display(ImageOutput(data=self.png(), format="png"))
        display(
            Markdown(
                "*A still of the explorer.* Run this notebook in Jupyter or Colab (with `ipywidgets`, "
                f"`{STATIC_ENV}` unset and fast mode off) to change the world with sliders and step it."
            )
        )

    def _ipython_display_(self) -> None:
        self.show()


def explorer(
    layout: str = "doors",
    n_agents: int = 4,
    door_period: tuple[float, float] = (6.0, 10.0),
    lidar_noise_std: float = 0.0,
    seed: int = 0,
    *,
    steps_per_click: int = 5,
    show_lidar: bool = True,
    static: bool | None = None,
) -> Explorer:
    """An explorer of one Mingle world; it displays itself as a cell's last expression.

    Args:
        layout, n_agents, door_period, lidar_noise_std, seed: the world's starting options
            (as in :func:`mingle.make_env`); the widgets change them.
        steps_per_click: control periods (0.1 s each) one Step click advances.
        show_lidar: draw the LiDAR beams.
        static: ``True`` for one rendered frame and a note, ``False`` for the widgets; ``None``
            chooses widgets only when ``ipywidgets`` imports, ``MINGLE_STATIC`` is unset and
            fast mode is off.
    """
    ex = Explorer(layout, n_agents, door_period, lidar_noise_std, seed, steps_per_click, show_lidar)
    if static is None:
        static = not use_widgets()
    if not static:
        ex.build_widget()
    return ex
