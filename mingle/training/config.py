"""Experiment configuration: Hydra's compose over the package's YAML (``mingle/configs``),
typed and checked by the schemas of :mod:`mingle.training.schema`."""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import fields

from hydra import compose, initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigAttributeError, ConfigKeyError, ValidationError
from torchrl.envs import EnvBase, RewardSum, StepCounter, TransformedEnv
from torchrl.envs.libs.vmas import VmasEnv

from ..curriculum import stage_env
from ..env import make_env
from ..world.config import WorldConfig
from .schema import (
    CLOSED,
    SEED,
    AlgoConfig,
    CurriculumConfig,
    LogConfig,
    Parts,
    TrainConfig,
    device_error,
    explain,
    not_an_option,
    typed,
    typed_env,
)

#: Overrides that restore the kit's learning signal from before it was fixed (the horizon as a
#: terminal, ``progress = 10 (d_prev - d)``, no time left in the state), for comparisons;
#: ``tests/test_original_signal.py`` checks them against that kit, to a tolerance measured across CPUs.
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
    ``python -m mingle train ...`` does, then checks every value. Its parts are typed
    (:mod:`mingle.training.schema`): ``OmegaConf.get_type(cfg.train)`` is ``TrainConfig``.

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
        except (HydraException, ValueError) as err:  # ValueError: Hydra's own, e.g. env=5
            raise ValueError(f"{_composition_error(err)} (overrides: {list(overrides)})") from None
    check_config(cfg)
    return cfg


def _composition_error(err: HydraException) -> str:
    """Hydra's error in one line: the key, the value and what it allows where a typed part
    rejected it (a wrong type, a key it does not have), else Hydra's words without its search
    path (e.g. ``algo=dqn``: the choices there are)."""
    cause = err.__cause__
    part = getattr(cause, "object_type", None)
    if isinstance(cause, (ConfigAttributeError, ConfigKeyError)) and part in CLOSED:  # train.lrr=1
        return not_an_option(part, cause.key)
    if isinstance(cause, ValidationError):  # train.epochs=1.5, train.lr=abc
        return explain(cause)
    lines = str(err).split("\nConfig search path:")[0].splitlines()
    return " ".join(line.strip() for line in lines if line.strip())


def check_config(cfg: DictConfig) -> Parts:
    """Raise ``ValueError`` naming the first key whose value is not allowed; return the typed parts.

    Each part is checked by its dataclass (:mod:`mingle.training.schema`), the Mingle world's
    options, the experiment's and each curriculum stage's, by :class:`WorldConfig`; here
    only what spans parts.
    """
    parts = Parts(
        train=typed(TrainConfig, cfg.train),
        algo=typed(AlgoConfig, cfg.algo),
        log=typed(LogConfig, cfg.log),
        env=typed_env(cfg.env),
        curriculum=typed(CurriculumConfig, cfg.get("curriculum") or {}),
    )
    t, env, algo = parts.train, parts.env, parts.algo
    if t.frames_per_batch % env.num_envs:
        raise ValueError(
            f"train.frames_per_batch ({t.frames_per_batch}) must be a multiple of env.num_envs ({env.num_envs})"
        )
    if env.kind == "vmas" and algo.critic == "centralised" and algo.critic_input in ("state", "pooled"):
        raise ValueError(
            f"algo.critic_input={algo.critic_input!r} reads the Mingle world's global 'state', which VMAS "
            "scenarios do not have: set algo.critic_input=observations"
        )
    if not SEED.ok(cfg.seed):
        raise ValueError(f"seed must be {SEED.allowed}, got {cfg.seed!r}")
    if device_error(cfg.device) is not None:
        raise ValueError(device_error(cfg.device))
    if env.kind == "mingle":
        world = {k: v for k, v in env_kwargs(cfg).items() if k != "horizon_as_terminal"}  # make_env's own
        _check_world(world, "env.")
        for stage in parts.curriculum.curriculum().stages:
            _check_world(stage_env(world, stage), f"curriculum stage {stage.name!r}: env.")
    return parts


def _check_world(options: dict, prefix: str) -> None:
    """:class:`WorldConfig`'s checks of the world ``options``, its message led by ``prefix``
    and the option's name."""
    allowed = [f.name for f in fields(WorldConfig)]
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValueError(f"{prefix}{unknown[0]} is not an option of the Mingle world; allowed: {', '.join(allowed)}")
    try:
        WorldConfig.from_kwargs(options)
    except ValueError as err:
        message = str(err)
        name = re.match(r"\w*", message).group()  # reward_terms['t'] ... names reward_terms
        raise ValueError(f"{prefix}{message}" if name in allowed else f"{prefix[:-1]}: {message}") from None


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
