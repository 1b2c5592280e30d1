"""Training: actor/critic builders, the PPO loop, checkpoints, evaluation, export.

Judging what training produced (intervals, comparisons, results files, plots) is
:mod:`mingle.judging`, one layer up.
"""

from .checkpoints import list_pretrained, load_checkpoint, load_policy, save_checkpoint
from .config import check_config, config, env_kwargs, make_training_env
from .evaluation import evaluate, evaluate_checkpoint, evaluate_episodes, without_state
from .export import export_policy
from .models import Standardise, make_actor, make_critic
from .ppo import TrainResult, resume, train

__all__ = [
    "Standardise",
    "TrainResult",
    "check_config",
    "config",
    "env_kwargs",
    "evaluate",
    "evaluate_checkpoint",
    "evaluate_episodes",
    "export_policy",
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
