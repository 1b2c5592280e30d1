"""One adapter for each kind of world the trainer runs (``env.kind``): the Mingle world and
VMAS's own scenarios.

The trainer, the configuration's checks and the networks ask the adapter, never the
simulator: how to build the world from the ``env`` part, its time step (s) and horizon
(steps), the options of its metrics, the entity sets a pooled critic reads, and what a
checkpoint records of it. A new kind of world is one more :class:`WorldKind` in :data:`KINDS`.

>>> kind = world_kind({"kind": "vmas", "scenario": "navigation"})
>>> kind.name, kind.world_metrics, kind.has_state
('vmas', False, False)
>>> world_kind({"kind": "mingle", "layout": "corridor"}).label({"layout": "corridor"})
'corridor'
"""

from __future__ import annotations

import re
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import fields
from typing import Any, ClassVar

import torch
from omegaconf import OmegaConf
from torchrl.envs import EnvBase, StepCounter, TransformedEnv
from torchrl.envs.libs.vmas import VmasEnv

from .env import horizon_of, make_env, scenario_of
from .world import config as world_config
from .world.metrics import metric_options

#: The keys of the ``env`` part that configure how a world runs rather than the world itself.
RUN_KEYS = ("kind", "num_envs", "horizon_as_terminal")


def world_options() -> list[str]:
    """The names of the Mingle world's options (:class:`~mingle.world.config.WorldConfig`'s
    fields), read when asked so that one declared later counts too."""
    return [f.name for f in fields(world_config.WorldConfig)]


class WorldKind(ABC):
    """What the trainer asks of a kind of world.

    ``world_metrics``: its steps carry the Mingle metrics and reward terms (success,
    contacts, ...), which evaluation and the per-iteration metrics read; ``has_state``: it
    gives a global ``"state"``; ``stages``: a curriculum can change its options; ``renders``:
    :func:`mingle.render_rollout` can draw it.
    """

    name: ClassVar[str] = ""
    world_metrics: ClassVar[bool] = False
    has_state: ClassVar[bool] = False
    stages: ClassVar[bool] = False
    renders: ClassVar[bool] = False

    @abstractmethod
    def label(self, env: Mapping[str, Any]) -> str:
        """The world's name in a run folder's name."""

    @abstractmethod
    def options(self, env: Mapping[str, Any]) -> dict[str, Any]:
        """The options the world is built with, from the ``env`` part."""

    def record(self, env: Mapping[str, Any]) -> dict[str, Any]:
        """What a checkpoint keeps of the world (its ``"env_kwargs"``)."""
        return self.options(env)

    @abstractmethod
    def make(self, env: Mapping[str, Any], num_envs: int, seed: int, device: str | torch.device) -> EnvBase:
        """The TorchRL environment of the ``env`` part: ``num_envs`` worlds side by side."""

    def check(self, env: Mapping[str, Any], where: str = "env.") -> None:  # noqa: B027 (optional hook)
        """Raise ``ValueError`` (its message led by ``where``) for options the world refuses."""

    def upgrade(self, env: Any, learner_gamma: float) -> None:  # noqa: B027 (optional hook)
        """Bring an ``env`` part written by an older kit up to date, in place."""

    @staticmethod
    def time_step(env: EnvBase) -> float:
        """The control period (s) of a built world."""
        return float(getattr(env, "base_env", env).world.dt)

    @staticmethod
    def horizon(env: EnvBase) -> int | None:
        """The episode length (steps) of a built world, ``None`` when it has none."""
        return horizon_of(env)

    def metric_options(self, env: EnvBase) -> dict[str, float]:
        """The keyword arguments of :func:`mingle.summarize` for a built world (its thresholds, s)."""
        return {"dt": self.time_step(env)}

    def entity_sets(self, env: EnvBase) -> dict[str, Any]:
        """The global state's parts and the constant entities a pooled critic reads."""
        raise ValueError("algo.critic_input='pooled' reads the Mingle world's state as sets: it needs env.kind=mingle")


def _plain(env: Mapping[str, Any]) -> dict[str, Any]:
    """The ``env`` part as a plain dict (a DictConfig resolved)."""
    return OmegaConf.to_container(env, resolve=True) if OmegaConf.is_config(env) else dict(env)


class MingleKind(WorldKind):
    """The Mingle world (:func:`mingle.make_env`); every ``env`` key but :data:`RUN_KEYS` is a world option."""

    name = "mingle"
    world_metrics = has_state = stages = renders = True

    def label(self, env: Mapping[str, Any]) -> str:
        return str(env["layout"])

    def options(self, env: Mapping[str, Any]) -> dict[str, Any]:
        data = _plain(env)
        options = {k: v for k, v in data.items() if k not in RUN_KEYS}
        if data.get("horizon_as_terminal"):
            options["horizon_as_terminal"] = True
        return options

    def make(self, env: Mapping[str, Any], num_envs: int, seed: int, device: str | torch.device) -> EnvBase:
        return make_env(num_envs=num_envs, seed=seed, device=device, **self.options(env))

    def check(self, env: Mapping[str, Any], where: str = "env.") -> None:  # noqa: B027 (optional hook)
        """:class:`~mingle.world.config.WorldConfig`'s checks of the world ``env`` makes, its message
        led by ``where`` and the option's name."""
        options = {k: v for k, v in self.options(env).items() if k != "horizon_as_terminal"}  # make_env's own
        allowed = world_options()
        unknown = sorted(set(options) - set(allowed))
        if unknown:
            raise ValueError(f"{where}{unknown[0]} is not an option of the Mingle world; allowed: {', '.join(allowed)}")
        try:
            world_config.WorldConfig.from_kwargs(options)
        except ValueError as err:
            message = str(err)
            name = re.match(r"\w*", message).group()  # reward_terms['t'] ... names reward_terms
            raise ValueError(f"{where}{message}" if name in allowed else f"{where[:-1]}: {message}") from None

    def upgrade(self, env: Any, learner_gamma: float) -> None:  # noqa: B027 (optional hook)
        """``env.gamma``, the discount of the potential-based ``progress`` term, is in the
        configuration since it stopped being taken from ``train.gamma`` unseen: a run folder
        from before gets the value its world was built with, the learner's."""
        if "gamma" not in env:
            env["gamma"] = float(learner_gamma)

    def metric_options(self, env: EnvBase) -> dict[str, float]:
        return metric_options(scenario_of(env).cfg)

    def entity_sets(self, env: EnvBase) -> dict[str, Any]:
        """``parts`` (the state's spec), ``door_centres`` [D, 2] and ``barrier_centres`` [K, 2] (m),
        and ``half_size`` (m): the arena's half extent."""
        scenario = scenario_of(env)
        return {
            "parts": scenario.state_parts(),
            "door_centres": scenario.doors.centres().cpu(),
            "barrier_centres": scenario.barriers.centres().cpu(),
            "half_size": scenario.layout.half_size,
        }


class VmasKind(WorldKind):
    """A VMAS scenario by name; every ``env`` key but :data:`RUN_KEYS`, ``n_agents``,
    ``max_steps`` and ``scenario`` is the scenario's own."""

    name = "vmas"
    OWN = (*RUN_KEYS, "scenario", "n_agents", "max_steps")

    def label(self, env: Mapping[str, Any]) -> str:
        return str(env["scenario"])

    def options(self, env: Mapping[str, Any]) -> dict[str, Any]:
        return {k: v for k, v in _plain(env).items() if k not in self.OWN}

    def record(self, env: Mapping[str, Any]) -> dict[str, Any]:
        return {"scenario": env["scenario"]}

    def make(self, env: Mapping[str, Any], num_envs: int, seed: int, device: str | torch.device) -> EnvBase:
        terminal = bool(env.get("horizon_as_terminal", False))
        base = VmasEnv(
            scenario=env["scenario"],
            num_envs=num_envs,
            continuous_actions=True,
            max_steps=env["max_steps"] if terminal else None,
            device=device,
            seed=seed,
            n_agents=env["n_agents"],
            **self.options(env),
        )
        out = TransformedEnv(base)
        if not terminal and env["max_steps"]:  # the horizon as a time limit: truncated, not terminated
            out.append_transform(StepCounter(max_steps=env["max_steps"]))
        return out


#: The kinds of world, by ``env.kind``.
KINDS: dict[str, WorldKind] = {kind.name: kind for kind in (MingleKind(), VmasKind())}


def world_kind(env: Mapping[str, Any]) -> WorldKind:
    """The adapter of the world the ``env`` part configures (its ``kind``)."""
    kind = env.get("kind") if hasattr(env, "get") else None  # env=5: no kind
    if kind not in KINDS:
        raise ValueError(f"env.kind must be one of {', '.join(map(repr, KINDS))}, got {kind!r}")
    return KINDS[kind]


def kind_of(env: EnvBase) -> WorldKind:
    """The adapter of a built world: the Mingle world's where it holds a
    :class:`~mingle.world.scenario.MingleScenario`, else VMAS's."""
    try:
        scenario_of(env)
    except ValueError:
        return KINDS["vmas"]
    return KINDS["mingle"]
