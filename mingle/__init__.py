"""Mingle: a teaching kit for cooperative multi-robot reinforcement learning.

The front door: the world, the env, training and evaluation, rendering, the shipped teams.
Statistics, comparisons and results files live in :mod:`mingle.judging`.
"""

from . import exercises, judging
from .curriculum import Curriculum, Scheduler, Stage, rolling_success_rule
from .env import GlobalState, make_env, make_world, scenario_of
from .grading import grade
from .policies import go_to_goal
from .render import Renderer, render_frame, render_gallery, render_rollout
from .training import (
    TrainResult,
    config,
    evaluate,
    evaluate_episodes,
    export_policy,
    list_pretrained,
    load_checkpoint,
    load_policy,
    make_actor,
    make_critic,
    resume,
    train,
)
from .version import __version__ as __version__  # the release, in a module every layer may import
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
    episode_metrics,
    list_layouts,
    load_layout,
    register_layout,
    summarize,
)

__all__ = [
    "exercises",
    "judging",
    "grade",
    "Curriculum",
    "Scheduler",
    "Stage",
    "rolling_success_rule",
    "TrainResult",
    "config",
    "evaluate",
    "evaluate_episodes",
    "episode_metrics",
    "export_policy",
    "list_pretrained",
    "load_checkpoint",
    "load_policy",
    "make_actor",
    "make_critic",
    "resume",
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
    "make_world",
    "register_layout",
    "render_frame",
    "render_gallery",
    "render_rollout",
    "Renderer",
    "scenario_of",
    "summarize",
]
