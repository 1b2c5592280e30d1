"""The Mingle world as a TorchRL environment."""

from __future__ import annotations

import torch
from tensordict import TensorDictBase
from torchrl.data import Composite, Unbounded
from torchrl.envs import EnvBase, StepCounter, Transform, TransformedEnv
from torchrl.envs.libs.vmas import VmasEnv

from .world import config as world_config
from .world.config import DEVICE, FLAG, NUM_ENVS_MAX, SEED, Rule, count, device_error, optional
from .world.scenario import MingleScenario

STATE_KEY = "state"
#: What :func:`make_env`'s own arguments allow (the world's options: :class:`WorldConfig`'s fields).
ARGUMENTS: dict[str, Rule] = {
    "num_envs": count(1, NUM_ENVS_MAX),
    "seed": optional(SEED, "None"),
    "device": DEVICE,
    "horizon_as_terminal": FLAG,
}
_INFO_STATE = ("agents", "info", "state")


class GlobalState(Transform):
    """Moves the world's global state from each robot's info to the root key ``"state"``.

    TorchRL's multi-agent convention (as in its SMACv2 wrapper) keeps shared data at the
    root: ``td["state"]`` is [*batch, state_dim] while ``td["agents", "observation"]`` is
    [*batch, n_agents, obs_dim]. Only a centralised critic should read it.
    """

    def __init__(self) -> None:
        super().__init__(in_keys=[_INFO_STATE], out_keys=[STATE_KEY])

    def _lift(self, td: TensorDictBase) -> TensorDictBase:
        state = td.pop(_INFO_STATE, None)
        if state is not None:
            td.set(STATE_KEY, state[..., 0, :])
        return td

    def _call(self, next_tensordict: TensorDictBase) -> TensorDictBase:
        return self._lift(next_tensordict)

    def _reset(self, tensordict: TensorDictBase, tensordict_reset: TensorDictBase) -> TensorDictBase:
        return self._lift(tensordict_reset)

    def transform_observation_spec(self, observation_spec: Composite) -> Composite:
        spec = observation_spec[_INFO_STATE]
        del observation_spec[_INFO_STATE]
        batch = observation_spec.shape
        observation_spec[STATE_KEY] = Unbounded(shape=(*batch, spec.shape[-1]), device=spec.device, dtype=spec.dtype)
        return observation_spec


def make_env(
    layout: str = "doors",
    n_agents: int = 4,
    num_envs: int = 64,
    seed: int | None = 0,
    device: str | torch.device = "cpu",
    max_steps: int | None = None,
    horizon_as_terminal: bool = False,
    **options,
) -> TransformedEnv:
    """A batched TorchRL environment of the Mingle world.

    Args:
        layout: a name from :func:`mingle.list_layouts`, or a layout dict.
        n_agents: robots per environment.
        num_envs: environments simulated together (the batch size).
        seed: seeds the world's random generator (same seed, same rollout on CPU).
        device: where the simulation runs (``"cpu"``, ``"cuda"``, ...).
        max_steps: episode horizon in steps of ``dt`` (0.1 s); ``None`` takes the layout's.
        horizon_as_terminal: report the horizon as ``terminated`` (VMAS's own convention, and
            the TorchRL tutorial's) instead of ``truncated``: only for like-for-like comparisons.
        **options: any field of :class:`~mingle.world.config.WorldConfig` (LiDAR noise,
            reward weights, door timing, ...).

    Returns:
        ``TransformedEnv`` over ``VmasEnv`` with the group ``"agents"`` (observation, action,
        reward, info with every metric and reward term), the global state at ``"state"`` and,
        at the horizon, ``("next", "truncated")`` and ``"done"`` True while ``"terminated"``
        stays False (a time limit is not a terminal; ``terminate_on_success`` gives one).

    >>> env = make_env(layout="corridor", n_agents=2, num_envs=3, seed=0)
    >>> td = env.rollout(horizon_of(env))
    >>> td["next", "truncated"][:, -1].all().item(), td["next", "terminated"].any().item()
    (True, False)
    """
    check_arguments(num_envs=num_envs, seed=seed, device=device, horizon_as_terminal=horizon_as_terminal)
    # the one declaration of the world's options, looked up now: one declared since import counts too
    options = {"layout": layout, "n_agents": n_agents, "max_steps": max_steps, **options}
    cfg = world_config.WorldConfig.from_kwargs(options)
    base = VmasEnv(
        scenario=MingleScenario(),
        num_envs=num_envs,
        continuous_actions=True,
        max_steps=cfg.horizon if horizon_as_terminal else None,
        seed=seed,
        device=device,
        clamp_actions=True,
        config=cfg,  # parsed once: the scenario takes it as it is
    )
    env = TransformedEnv(base, GlobalState())
    if not horizon_as_terminal:  # the time limit as truncation, as TorchRL's VmasEnv advises
        env.append_transform(StepCounter(max_steps=cfg.horizon))
    return env


def check_arguments(**values) -> None:
    """Raise ``ValueError`` naming the first of :func:`make_env`'s own arguments whose value
    its rule in :data:`ARGUMENTS` does not allow (a device: what this machine has)."""
    for name, value in values.items():
        if name == "device" and device_error(value) is not None:
            raise ValueError(device_error(value))
        if not ARGUMENTS[name].ok(value):
            raise ValueError(f"{name} must be {ARGUMENTS[name].allowed}, got {value!r}")


def horizon_of(env: EnvBase) -> int | None:
    """The episode length (steps) of a TorchRL env: its ``StepCounter``'s limit, else the
    base env's ``max_steps`` (``None`` if it has neither)."""
    transform = getattr(env, "transform", None)
    for t in [transform, *getattr(transform, "transforms", [])]:
        if isinstance(t, StepCounter) and t.max_steps is not None:
            return int(t.max_steps)
    inner = getattr(env, "base_env", env)
    return getattr(inner, "max_steps", None)


def scenario_of(env: EnvBase | object) -> MingleScenario:
    """The :class:`MingleScenario` inside a TorchRL env or a VMAS environment."""
    # TorchRL's wrappers hand an attribute they lack to what they wrap, down to VMAS's environment
    scenario = getattr(getattr(env, "base_env", env), "scenario", None)
    if not isinstance(scenario, MingleScenario):
        raise ValueError(f"expected an environment of the Mingle world, got {type(env).__name__}")
    return scenario


def make_world(
    layout="open", n_agents: int = 1, num_envs: int = 1, seed: int = 0, device: str | torch.device = "cpu", **options
):
    """The raw VMAS environment of the Mingle world and its scenario, reset, for scripting.

    Step it with one ``[num_envs, 2]`` action tensor (v m/s, w rad/s) per robot:
    ``env.step([action] * n_agents)``; put robots where you want with ``scenario.place``.
    Training and evaluation use :func:`make_env` (TorchRL) instead.

    >>> env, scenario = make_world(layout="open", n_agents=1)
    >>> scenario.place(pos=[[0.0, 0.0]], heading=[0.0], goal=[[1.0, 0.0]])
    >>> _ = env.step([torch.tensor([[0.2, 0.0]])])  # 0.2 m/s for 0.1 s
    >>> round(scenario.view.dist.item(), 3)  # 1 m - 0.02 m
    0.98

    Defined in chapter 3 (the Mingle world).
    """
    import vmas

    env = vmas.make_env(
        scenario=MingleScenario(),
        num_envs=num_envs,
        device=device,
        continuous_actions=True,
        seed=seed,
        layout=layout,
        n_agents=n_agents,
        **options,
    )
    env.reset()
    return env, env.scenario
