"""Experiment configuration: Hydra's compose over the package's YAML (``mingle/configs``)."""

from __future__ import annotations

from collections.abc import Sequence

import torch
from hydra import compose, initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from torchrl.envs import EnvBase, RewardSum, StepCounter, TransformedEnv
from torchrl.envs.libs.vmas import VmasEnv

from ..env import make_env

#: Overrides that restore the kit's learning signal from before it was fixed (the horizon as a
#: terminal, ``progress = 10 (d_prev - d)``, no time left in the state), for comparisons;
#: ``tests/test_original_signal.py`` checks them bit for bit against that kit.
ORIGINAL_SIGNAL = (
    "env.horizon_as_terminal=true",
    "+env.time_in_state=false",
    "+env.reward.progress=0.0",
    "+env.reward.distance=0.0",
    "+env.reward.distance_progress=10.0",
)

# The step size and entropy bonus of the default configuration before benchmarks/tuning_doors.py
# chose today's (train.lr=2e-3, train.entropy_coeff=3e-3): the shipped teams, the CTDE and
# curriculum comparisons and the untuned arms of the benchmarks were trained with these.
UNTUNED = ("train.lr=3e-4", "train.entropy_coeff=1e-2")

_ENV_RESERVED = {"kind", "num_envs", "max_steps", "layout", "n_agents", "scenario", "horizon_as_terminal"}


def config(overrides: Sequence[str] = ()) -> DictConfig:
    """The experiment configuration with Hydra-style ``overrides``.

    ``mingle.config(["env.layout=intersection", "algo=ippo", "train.frames=300000"])``
    composes ``config.yaml`` with its groups (``env``, ``algo``, ``experiment``) exactly as
    ``python -m mingle train ...`` does, then checks every value.

    >>> cfg = config(["algo=ippo", "train.frames=300000"])
    >>> cfg.algo.critic, cfg.train.frames, cfg.env.layout
    ('local', 300000, 'doors')

    Defined in chapter 5 (CTDE).
    """
    if isinstance(overrides, str):
        raise ValueError("overrides must be a list of strings such as ['algo=ippo'], not one string")
    if GlobalHydra.instance().is_initialized():
        GlobalHydra.instance().clear()
    with initialize_config_module(config_module="mingle.configs", version_base="1.3"):
        try:
            cfg = compose(config_name="config", overrides=list(overrides))
        except HydraException as err:  # e.g. algo=dqn: say what exists, without Hydra's search path
            lines = str(err).split("\nConfig search path:")[0].splitlines()
            message = " ".join(line.strip() for line in lines if line.strip())
            raise ValueError(f"{message} (overrides: {list(overrides)})") from None
    check_config(cfg)
    return cfg


def _positive_int(cfg: DictConfig, key: str) -> None:
    value = OmegaConf.select(cfg, key)
    if not isinstance(value, int) or isinstance(value, bool) or value < 1:
        raise ValueError(f"{key} must be a positive integer, got {value!r}")


def _in_range(cfg: DictConfig, key: str, low: float, high: float, open_low: bool = False) -> None:
    value = OmegaConf.select(cfg, key)
    ok = isinstance(value, (int, float)) and (low < value if open_low else low <= value) and value <= high
    if not ok:
        bracket = "(" if open_low else "["
        raise ValueError(f"{key} must be in {bracket}{low}, {high}], got {value!r}")


def check_config(cfg: DictConfig) -> None:
    """Raise ``ValueError`` naming the first key whose value is out of range."""
    for key in ("train.frames", "train.frames_per_batch", "train.epochs", "train.minibatch_size", "env.num_envs"):
        _positive_int(cfg, key)
    t = cfg.train
    if t.minibatch_size > t.frames_per_batch:
        raise ValueError(
            f"train.minibatch_size ({t.minibatch_size}) must be <= train.frames_per_batch ({t.frames_per_batch})"
        )
    if t.frames_per_batch % cfg.env.num_envs:
        raise ValueError(
            f"train.frames_per_batch ({t.frames_per_batch}) must be a multiple of env.num_envs ({cfg.env.num_envs})"
        )
    if t.frames < t.frames_per_batch:
        raise ValueError(f"train.frames ({t.frames}) must be >= train.frames_per_batch ({t.frames_per_batch})")
    _in_range(cfg, "train.lr", 0.0, 1.0, open_low=True)
    episodes = cfg.log.get("eval_episodes", 0)
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 0:
        raise ValueError(f"log.eval_episodes must be an integer >= 0 (0: no final evaluation), got {episodes!r}")
    if cfg.train.get("lr_final") is not None:
        _in_range(cfg, "train.lr_final", 0.0, 1.0)
    _in_range(cfg, "train.gamma", 0.0, 1.0, open_low=True)
    _in_range(cfg, "train.lmbda", 0.0, 1.0)
    _in_range(cfg, "train.clip_epsilon", 0.0, 1.0, open_low=True)
    _in_range(cfg, "train.entropy_coeff", 0.0, 1.0)
    _in_range(cfg, "train.penalty_warmup", 0.0, 1.0)
    _in_range(cfg, "train.penalty_start", 0.0, 1.0)
    _in_range(cfg, "train.max_grad_norm", 0.0, float("inf"), open_low=True)
    if cfg.train.critic_loss not in ("l2", "l1", "smooth_l1"):
        raise ValueError(f"train.critic_loss must be 'l2', 'l1' or 'smooth_l1', got {cfg.train.critic_loss!r}")
    if cfg.env.kind not in ("mingle", "vmas"):
        raise ValueError(f"env.kind must be 'mingle' or 'vmas', got {cfg.env.kind!r}")
    if cfg.algo.critic not in ("centralised", "local"):
        raise ValueError(f"algo.critic must be 'centralised' or 'local', got {cfg.algo.critic!r}")
    if cfg.algo.critic_input not in ("state", "observations", "pooled"):
        raise ValueError(
            f"algo.critic_input must be 'state', 'observations' or 'pooled', got {cfg.algo.critic_input!r}"
        )
    if cfg.env.kind == "vmas" and cfg.algo.critic == "centralised" and cfg.algo.critic_input in ("state", "pooled"):
        raise ValueError(
            f"algo.critic_input={cfg.algo.critic_input!r} reads the Mingle world's global 'state', which VMAS "
            "scenarios do not have: set algo.critic_input=observations"
        )
    try:
        torch.device(cfg.device)
    except RuntimeError:
        raise ValueError(f"device must be a torch device such as 'cpu' or 'cuda', got {cfg.device!r}") from None


def env_kwargs(cfg: DictConfig) -> dict:
    """The ``mingle.make_env`` keyword arguments of the configured world (without num_envs)."""
    env = OmegaConf.to_container(cfg.env, resolve=True)
    options = {k: v for k, v in env.items() if k not in _ENV_RESERVED}
    options.setdefault("gamma", float(cfg.train.gamma))  # progress is potential-based for the learner's discount
    if env.get("horizon_as_terminal"):
        options["horizon_as_terminal"] = True
    return {"layout": env["layout"], "n_agents": env["n_agents"], "max_steps": env["max_steps"], **options}


def make_training_env(cfg: DictConfig, num_envs: int | None = None, seed: int | None = None) -> EnvBase:
    """The configured environment, with each robot's episode return summed at
    ``("agents", "episode_reward")``."""
    num_envs = cfg.env.num_envs if num_envs is None else num_envs
    seed = cfg.seed if seed is None else seed
    episode_reward = RewardSum(in_keys=[("agents", "reward")], out_keys=[("agents", "episode_reward")])
    if cfg.env.kind == "mingle":
        env = make_env(num_envs=num_envs, seed=seed, device=cfg.device, **env_kwargs(cfg))
        env.append_transform(episode_reward)
        return env
    extra = {k: v for k, v in OmegaConf.to_container(cfg.env, resolve=True).items() if k not in _ENV_RESERVED}
    terminal = bool(cfg.env.get("horizon_as_terminal", False))
    env = VmasEnv(
        scenario=cfg.env.scenario,
        num_envs=num_envs,
        continuous_actions=True,
        max_steps=cfg.env.max_steps if terminal else None,
        device=cfg.device,
        seed=seed,
        n_agents=cfg.env.n_agents,
        **extra,
    )
    env = TransformedEnv(env)
    if not terminal and cfg.env.max_steps:  # the horizon as a time limit: truncated, not terminated
        env.append_transform(StepCounter(max_steps=cfg.env.max_steps))
    env.append_transform(episode_reward)
    return env
