"""Training: actor/critic builders, the PPO loop, checkpoints, evaluation."""

from .checkpoints import list_pretrained, load_checkpoint, load_policy, save_checkpoint
from .config import check_config, config, env_kwargs, make_training_env
from .evaluation import evaluate, without_state
from .models import Standardise, make_actor, make_critic
from .ppo import TrainResult, train

__all__ = [
    "Standardise",
    "TrainResult",
    "check_config",
    "config",
    "env_kwargs",
    "evaluate",
    "list_pretrained",
    "load_checkpoint",
    "load_policy",
    "make_actor",
    "make_critic",
    "make_training_env",
    "save_checkpoint",
    "train",
    "without_state",
]
