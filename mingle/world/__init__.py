"""The simulated world: layouts, robots, LiDAR, doors, rewards and metrics."""

from .config import DEFAULT_REWARD_WEIGHTS, WorldConfig
from .layouts import Layout, list_layouts, load_layout, register_layout
from .metrics import StepView, episode_metrics, summarize
from .robots import ROBOTS, RobotSpec
from .scenario import METRIC_KEYS, MingleScenario
from .sensing import LidarModel

__all__ = [
    "DEFAULT_REWARD_WEIGHTS",
    "METRIC_KEYS",
    "ROBOTS",
    "Layout",
    "LidarModel",
    "MingleScenario",
    "RobotSpec",
    "StepView",
    "WorldConfig",
    "episode_metrics",
    "list_layouts",
    "load_layout",
    "register_layout",
    "summarize",
]
