"""Evaluation with decentralised execution: each robot acts on its own observation only.

The one definition of the evaluation seed (:data:`EVAL_SEED`), of the ways of acting a team is
judged by (:data:`ACTIONS`) and of evaluating a checkpoint (:func:`evaluate_checkpoint`): the
final evaluation of a run, ``python -m mingle evaluate`` and the comparisons in
:mod:`mingle.judging` all go through them.
"""

from __future__ import annotations

import math
from numbers import Integral

import torch
from tensordict import TensorDictBase
from torchrl.envs import EnvBase, ExcludeTransform, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type

from ..env import horizon_of, make_env, scenario_of
from ..world.metrics import episode_metrics, metric_options, summarize  # the world's own thresholds
from .checkpoints import load_checkpoint, load_policy
from .models import STATE_KEY

EVAL_SEED = 10_000  # evaluation seeds start here, clear of the training seeds (0, 1, ...)
ACTIONS = {"sampled": False, "mode": True}  # each way of acting -> evaluate(deterministic=...)


def json_safe(data):
    """``data`` with every NaN or infinite float (a metric over no episodes, a time to goal no
    robot reached) as ``None``, so ``json.dumps`` writes ``null``, which strict JSON readers take.

    >>> import json
    >>> json.dumps(json_safe({"time_to_goal_s": float("nan"), "runs": [1.0, float("inf")]}))
    '{"time_to_goal_s": null, "runs": [1.0, null]}'
    """
    if isinstance(data, dict):
        return {k: json_safe(v) for k, v in data.items()}
    if isinstance(data, (list, tuple)):
        return [json_safe(v) for v in data]
    if isinstance(data, torch.Tensor) and data.numel() == 1 or getattr(data, "ndim", None) == 0:
        data = data.item()  # a one-number tensor, a numpy scalar
    if isinstance(data, float) and not math.isfinite(data):
        return None
    return data


def without_state(env: EnvBase) -> EnvBase:
    """``env`` with the global ``"state"`` removed from everything it returns (``env`` itself
    when it has none, e.g. after a student's own ``ExcludeTransform("state")``)."""
    if STATE_KEY not in env.observation_spec.keys():
        return env
    return TransformedEnv(env, ExcludeTransform(STATE_KEY), auto_unwrap=False)


def evaluate(
    policy,
    env: EnvBase,
    n_episodes: int = 200,
    seed: int = EVAL_SEED,
    max_steps: int | None = None,
    deterministic: bool = True,
) -> dict:
    """Metrics of ``policy`` over ``n_episodes`` episodes of ``env`` (one per environment per round).

    The global state is stripped before the policy sees anything, actions are the mode of
    the policy's distribution (or samples from it, with ``deterministic=False``: the noise
    can break symmetric stand-offs), and round ``k`` reseeds the env with ``seed + k`` (choose
    seeds the training never used). Returns :func:`mingle.summarize`'s dictionary
    (success rate, returns, time-to-goal, collisions by type, collision-free rate, idle
    and blocked robots, deadlock rate) for exactly ``n_episodes`` episodes.

    >>> import mingle
    >>> env = mingle.make_env(layout="doors", n_agents=4, num_envs=10)
    >>> out = evaluate(mingle.load_policy("doors-4", env=env), env, n_episodes=10, seed=EVAL_SEED)
    >>> out["episodes"], sorted(out)[:3]
    (10.0, ['arrival_rate', 'blocked_agents', 'collision_free_rate'])

    Defined in chapter 8 (judging a team).
    """
    scenario = scenario_of(env)
    episodes = rollout_episodes(policy, env, n_episodes, seed, max_steps, deterministic)
    return summarize(episodes, **metric_options(scenario.cfg))


def evaluate_episodes(
    policy,
    env: EnvBase,
    n_episodes: int = 200,
    seed: int = EVAL_SEED,
    max_steps: int | None = None,
    deterministic: bool = True,
) -> dict[str, torch.Tensor]:
    """:func:`evaluate`, episode by episode: the same episodes, one value per episode.

    Returns :func:`mingle.episode_metrics`'s dictionary: tensors [n_episodes] under
    :func:`evaluate`'s keys (their means are its summary, time-to-goal aside) and
    ``time_to_goal_s`` [n_episodes, n_agents] (s, nan for robots that never arrived).
    Episode ``i`` of round ``k`` is environment ``i - k * num_envs`` reseeded with
    ``seed + k``, so :func:`mingle.render_gallery` with that seed replays it.
    """
    scenario = scenario_of(env)
    episodes = rollout_episodes(policy, env, n_episodes, seed, max_steps, deterministic)
    return episode_metrics(episodes, **metric_options(scenario.cfg))


def rollout_episodes(
    policy,
    env: EnvBase,
    n_episodes: int = 200,
    seed: int = EVAL_SEED,
    max_steps: int | None = None,
    deterministic: bool = True,
) -> TensorDictBase:
    """The rollout [n_episodes, T] behind :func:`evaluate`: decentralised, reseeded per round."""
    if isinstance(n_episodes, bool) or not isinstance(n_episodes, int) or n_episodes < 1:
        raise ValueError(f"n_episodes must be a positive integer, got {n_episodes!r}")
    if isinstance(seed, bool) or not isinstance(seed, Integral):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    if max_steps is not None and (isinstance(max_steps, bool) or not isinstance(max_steps, int) or max_steps < 1):
        raise ValueError(f"max_steps must be None or a positive integer (steps), got {max_steps!r}")
    horizon = max_steps or horizon_of(env)
    local = without_state(env)
    rounds = math.ceil(n_episodes / env.batch_size[0])
    rollouts: list[TensorDictBase] = []
    mode = ExplorationType.DETERMINISTIC if deterministic else ExplorationType.RANDOM
    with torch.no_grad(), set_exploration_type(mode):
        for k in range(rounds):
            torch.manual_seed(seed + k)  # the policy's own samples, when it samples
            local.set_seed(seed + k)
            rollouts.append(local.rollout(horizon, policy=policy, break_when_any_done=False))
    return torch.cat(rollouts, 0)[:n_episodes]


def evaluate_checkpoint(
    checkpoint,
    episodes: int = 500,
    eval_seed: int = EVAL_SEED,
    num_envs: int = 100,
    world: dict | None = None,
    actions: tuple[str, ...] = tuple(ACTIONS),
) -> dict[str, dict[str, float]]:
    """:func:`evaluate`'s metrics of a checkpoint's policy (a file or a shipped name), per way of
    acting in ``actions`` (keys of :data:`ACTIONS`), on ``episodes`` episodes from ``eval_seed``
    on, ``min(num_envs, episodes)`` at a time: in ``world`` (``make_env`` options) or, by
    default, in the world the checkpoint last trained in.

    >>> out = evaluate_checkpoint("doors-4", episodes=4, actions=("mode",))
    >>> list(out), out["mode"]["episodes"]
    (['mode'], 4.0)
    """
    unknown = [a for a in actions if a not in ACTIONS]
    if not actions or unknown:
        raise ValueError(f"actions must be some of {list(ACTIONS)}, got {list(actions)}")
    kwargs = world if world is not None else load_checkpoint(checkpoint)["env_kwargs"]
    env = make_env(num_envs=min(num_envs, episodes), seed=eval_seed, **kwargs)
    policy = load_policy(checkpoint, env=env)
    return {a: evaluate(policy, env, episodes, seed=eval_seed, deterministic=ACTIONS[a]) for a in actions}
