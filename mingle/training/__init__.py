"""Training: actor/critic builders, the PPO loop, checkpoints, evaluation."""

from .checkpoints import list_pretrained, load_checkpoint, load_policy, save_checkpoint
from .comparison import comparison_summary, plot_comparison, plot_sensing_grid
from .config import check_config, config, env_kwargs, make_training_env
from .evaluation import evaluate, evaluate_episodes, without_state
from .export import export_policy
from .models import Standardise, make_actor, make_critic
from .ppo import TrainResult, resume, train
from .stats import (
    Interval,
    bootstrap_ci,
    detectable_difference,
    power,
    seeds_per_arm,
    t_critical,
    t_interval,
    welch_interval,
    wilson_interval,
)
from .sweeps import aggregate, benchmark_results, find_runs, frames_to_reach, plot_aggregate, read_run

__all__ = [
    "Standardise",
    "TrainResult",
    "check_config",
    "config",
    "env_kwargs",
    "aggregate",
    "benchmark_results",
    "comparison_summary",
    "plot_comparison",
    "plot_sensing_grid",
    "evaluate",
    "evaluate_episodes",
    "Interval",
    "bootstrap_ci",
    "detectable_difference",
    "power",
    "seeds_per_arm",
    "t_critical",
    "t_interval",
    "welch_interval",
    "wilson_interval",
    "export_policy",
    "find_runs",
    "frames_to_reach",
    "plot_aggregate",
    "read_run",
    "list_pretrained",
    "load_checkpoint",
    "load_policy",
    "make_actor",
    "make_critic",
    "make_training_env",
    "save_checkpoint",
    "resume",
    "train",
    "without_state",
]
