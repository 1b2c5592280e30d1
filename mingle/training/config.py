"""Experiment configuration: Hydra's compose over the package's YAML (``mingle/configs``),
typed and checked by the schemas of :mod:`mingle.training.schema`."""

from __future__ import annotations

from collections.abc import Sequence

from hydra import compose, initialize_config_module
from hydra.core.global_hydra import GlobalHydra
from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import ConfigAttributeError, ConfigKeyError, ValidationError
from torchrl.envs import EnvBase, RewardSum

from ..adapter import world_kind
from ..curriculum import stage_env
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

# The minibatch of the default configuration before benchmarks/learning_per_frame_confirm.py
# chose today's 1,500 (four times the gradient steps on each batch): the shipped doors-4 team,
# time_to_competence and the tuning sweep were trained with it, and pin it.
OLD_MINIBATCH = ("train.minibatch_size=6000",)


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


_CHECKED: dict[int, tuple[str, Parts]] = {}  # id of a checked configuration -> (its text, its parts)


def check_config(cfg: DictConfig) -> Parts:
    """Raise ``ValueError`` naming the first key whose value is not allowed; return the typed parts.

    Each part is checked by its dataclass (:mod:`mingle.training.schema`), the world's options,
    the experiment's and each curriculum stage's, by its kind's adapter (:mod:`mingle.adapter`;
    the Mingle world's: :class:`WorldConfig`); here only what spans parts. A configuration is
    checked once: asked again about the same one, unchanged (``mingle.train(mingle.config(...))``),
    it returns the parts it found.
    """
    text = _text(cfg)
    seen = _CHECKED.get(id(cfg))
    if text is not None and seen is not None and seen[0] == text:
        return seen[1]
    parts = _check(cfg)
    if text is not None:
        if len(_CHECKED) >= 8:  # a few recent ones: a run checks its own twice at most
            _CHECKED.pop(next(iter(_CHECKED)))
        _CHECKED[id(cfg)] = (text, parts)
    return parts


def _text(cfg: DictConfig) -> str | None:
    """The configuration as YAML, what tells a changed one; None when it holds objects YAML cannot write."""
    try:
        return OmegaConf.to_yaml(cfg, resolve=True)
    except Exception:  # noqa: BLE001 - a user's callable reward term, an unresolvable value: check it anew
        return None


def _check(cfg: DictConfig) -> Parts:
    parts = Parts(
        train=typed(TrainConfig, cfg.train),
        algo=typed(AlgoConfig, cfg.algo),
        log=typed(LogConfig, cfg.log),
        env=typed_env(cfg.env),
        curriculum=typed(CurriculumConfig, cfg.get("curriculum") or {}),
    )
    t, env, algo, kind = parts.train, parts.env, parts.algo, world_kind(cfg.env)
    if t.frames_per_batch % env.num_envs:
        raise ValueError(
            f"train.frames_per_batch ({t.frames_per_batch}) must be a multiple of env.num_envs ({env.num_envs})"
        )
    if not kind.has_state and algo.critic == "centralised" and algo.critic_input in ("state", "pooled"):
        raise ValueError(
            f"algo.critic_input={algo.critic_input!r} reads the Mingle world's global 'state', which VMAS "
            "scenarios do not have: set algo.critic_input=observations"
        )
    if not SEED.ok(cfg.seed):
        raise ValueError(f"seed must be {SEED.allowed}, got {cfg.seed!r}")
    if device_error(cfg.device) is not None:
        raise ValueError(device_error(cfg.device))
    kind.check(cfg.env, "env.")
    stages = parts.curriculum.curriculum().stages
    if stages and not kind.stages:
        raise ValueError(f"a curriculum needs the Mingle world (env.kind=mingle), not env.kind={kind.name!r}")
    for stage in stages:
        kind.check(
            stage_env(OmegaConf.to_container(cfg.env, resolve=True), stage), f"curriculum stage {stage.name!r}: env."
        )
    return parts


def env_kwargs(cfg: DictConfig) -> dict:
    """What a checkpoint records of the configured world (``cfg``: the configuration or its
    ``env`` part): for the Mingle world, the ``mingle.make_env`` keyword arguments (without num_envs)."""
    env = cfg.env if "env" in cfg else cfg
    return world_kind(env).record(env)


def make_training_env(cfg: DictConfig, num_envs: int | None = None, seed: int | None = None) -> EnvBase:
    """The configured environment, with each robot's episode return summed at
    ``("agents", "episode_reward")``; built from the ``env`` part by its kind's adapter."""
    num_envs = cfg.env.num_envs if num_envs is None else num_envs
    seed = cfg.seed if seed is None else seed
    env = world_kind(cfg.env).make(cfg.env, num_envs=num_envs, seed=seed, device=cfg.device)
    env.append_transform(RewardSum(in_keys=[("agents", "reward")], out_keys=[("agents", "episode_reward")]))
    return env
