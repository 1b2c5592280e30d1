"""Mingle: a teaching kit for cooperative multi-robot reinforcement learning."""

from . import exercises
from .env import GlobalState, make_env, scenario_of
from .policies import go_to_goal
from .render import Renderer, render_frame, render_rollout
from .training import (
    TrainResult,
    config,
    evaluate,
    list_pretrained,
    load_checkpoint,
    load_policy,
    make_actor,
    make_critic,
    train,
)
from .world import (
    DEFAULT_REWARD_WEIGHTS,
    METRIC_KEYS,
    ROBOTS,
    Layout,
    LidarModel,
    MingleScenario,
    RobotSpec,
    StepView,
    WorldConfig,
    list_layouts,
    load_layout,
    register_layout,
    summarize,
)

__version__ = "0.1.0"

__all__ = [
    "exercises",
    "TrainResult",
    "config",
    "evaluate",
    "list_pretrained",
    "load_checkpoint",
    "load_policy",
    "make_actor",
    "make_critic",
    "train",
    "DEFAULT_REWARD_WEIGHTS",
    "METRIC_KEYS",
    "ROBOTS",
    "GlobalState",
    "Layout",
    "LidarModel",
    "MingleScenario",
    "RobotSpec",
    "StepView",
    "WorldConfig",
    "go_to_goal",
    "list_layouts",
    "load_layout",
    "make_env",
    "register_layout",
    "render_frame",
    "render_rollout",
    "Renderer",
    "scenario_of",
    "summarize",
]
