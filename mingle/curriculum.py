"""Curriculum learning: a sequence of worlds, easy to hard, and a rule for moving on.

A curriculum is data (``mingle/configs/curriculum/*.yaml``): a list of **stages**, each a
set of world options laid over the experiment's ``env`` config — the number of robots,
the layout, the number of obstacles, the doors' timing, the spacing of goals and the
LiDAR's noise. Training starts on the first stage. After every iteration the
:class:`Scheduler` asks its **promotion rule** whether the team is ready for the next
one; by default that is when the success rate averaged over the last ``window``
iterations reaches ``threshold`` and the team has spent at least ``min_frames`` frames on
the stage (a dwell time, so that one lucky batch does not promote it). The last stage
keeps the rest of the frame budget.

The policy and the critic carry over from stage to stage: the actor is shared by every
robot and reads only its own observation, and the ``pooled`` critic summarises the team
with a mean and a max over robots, so neither depends on how many robots there are.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .world import config as world_config

#: The world options a stage may change: those :class:`WorldConfig` declares with ``stage=True``.
STAGE_OPTIONS = world_config.stage_options()


@dataclass(frozen=True)
class Stage:
    """One world of a curriculum: a name and the ``make_env`` options it changes."""

    name: str
    env: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        allowed = world_config.stage_options()  # asked here: an option declared later counts too
        unknown = sorted(set(self.env) - allowed)
        if unknown:
            raise ValueError(f"stage {self.name!r}: unknown option(s) {unknown}; allowed: {sorted(allowed)}")


@dataclass(frozen=True)
class Curriculum:
    """Stages and the default promotion rule's parameters.

    Attributes:
        stages: the worlds, easiest first.
        threshold: rolling success rate (0-1) that promotes to the next stage.
        window: iterations in the rolling average (at least 1).
        min_frames: frames (team steps) the team spends on a stage before it can move on.
    """

    name: str
    stages: tuple[Stage, ...]
    threshold: float = 0.8
    window: int = 3
    min_frames: int = 0

    def __post_init__(self) -> None:
        if not 0 < self.threshold <= 1:
            raise ValueError(f"curriculum.threshold must be in (0, 1], got {self.threshold}")
        if not isinstance(self.window, int) or self.window < 1:
            raise ValueError(f"curriculum.window must be an integer >= 1, got {self.window!r}")
        if not isinstance(self.min_frames, int) or self.min_frames < 0:
            raise ValueError(f"curriculum.min_frames must be an integer >= 0, got {self.min_frames!r}")
        names = [s.name for s in self.stages]
        if len(set(names)) != len(names):
            raise ValueError(f"curriculum {self.name!r}: stage names must be unique, got {names}")

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> Curriculum:
        """From the YAML form: ``{name, threshold, window, min_frames, stages: [{name, ...options}]}``."""
        allowed = {"name", "threshold", "window", "min_frames", "stages"}
        unknown = sorted(set(data) - allowed)
        if unknown:
            raise ValueError(f"unknown curriculum key(s) {unknown}; allowed: {sorted(allowed)}")
        stages = []
        for i, raw in enumerate(data.get("stages") or ()):
            raw = dict(raw)
            stages.append(Stage(str(raw.pop("name", f"stage{i}")), raw))
        return cls(
            name=str(data.get("name", "custom")),
            stages=tuple(stages),
            threshold=float(data.get("threshold", 0.8)),
            window=int(data.get("window", 3)),
            min_frames=int(data.get("min_frames", 0)),
        )


PromotionRule = Callable[[Sequence[float], int, Curriculum], bool]


def rolling_success_rule(success: Sequence[float], frames_in_stage: int, curriculum: Curriculum) -> bool:
    """Promote once the mean of the last ``window`` success rates reaches ``threshold``
    and the stage has had ``min_frames`` frames. ``success`` holds this stage's iterations."""
    w = curriculum.window
    if len(success) < w or frames_in_stage < curriculum.min_frames:
        return False
    return sum(success[-w:]) / w >= curriculum.threshold


class Scheduler:
    """Tracks the current stage and decides promotions; keeps a log of every transition.

    ``scheduler.update(success_rate, frames)`` after each iteration (``frames``: the
    training's total so far) returns True when the team moves to the next stage.
    """

    def __init__(self, curriculum: Curriculum, rule: PromotionRule = rolling_success_rule) -> None:
        if not curriculum.stages:
            raise ValueError(f"curriculum {curriculum.name!r} has no stages")
        self.curriculum, self.rule = curriculum, rule
        self.index = 0
        self.success: list[float] = []
        self.stage_start = 0
        self.transitions: list[dict[str, Any]] = [{"stage": 0, "name": self.stage.name, "frames": 0, "reason": "start"}]

    @property
    def stage(self) -> Stage:
        return self.curriculum.stages[self.index]

    @property
    def last(self) -> bool:
        return self.index == len(self.curriculum.stages) - 1

    def update(self, success_rate: float, frames: int) -> bool:
        self.success.append(float(success_rate))
        if self.last or not self.rule(self.success, frames - self.stage_start, self.curriculum):
            return False
        rolled = sum(self.success[-self.curriculum.window :]) / min(len(self.success), self.curriculum.window)
        self.index += 1
        self.transitions.append(
            {"stage": self.index, "name": self.stage.name, "frames": frames, "reason": f"rolling success {rolled:.2f}"}
        )
        self.success, self.stage_start = [], frames
        return True


def stage_env(env: Mapping[str, Any], stage: Stage) -> dict[str, Any]:
    """The experiment's ``env`` options with the stage's laid over them."""
    return {**dict(env), **dict(stage.env)}
