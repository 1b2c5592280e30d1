"""Chapter 4's pipeline as the student builds it, and training with the student's own PPO arithmetic.

Chapter 4 builds MAPPO from TorchRL's parts: the policy, the critic, the loss, the buffer, the
collector and the loop body (``mingle.exercises.ch04``), and writes the clipped surrogate, GAE
with the truncation bootstrap and the per-robot advantage normalisation. This module holds what
the chapter hands to the kit once the student has built it:

- :class:`OwnPartsLoss`: TorchRL's loss with the student's GAE, normalisation and surrogate in
  place of TorchRL's (the chapter's ``OWN_PARTS`` switch); the critic and entropy terms, and the
  random draw of the entropy estimate, stay TorchRL's, so that the random stream is the same;
- :func:`run_parts`: the chapter's pipeline from its settings and its parts, seeded as the
  chapter and ``mingle.train`` seed;
- :func:`check_own_parts`: a run with the student's parts against the kit's reference run,
  iteration by iteration, naming the first part that differs.

It sits with the exercises since it runs the student's answers. ``mingle.train``
(``mingle/training/ppo.py``) is the same pipeline with logging, checkpoints and
callbacks: its models are :func:`mingle.training.models.make_actor` and ``make_critic``, its loop
body ``_update``.
"""

from __future__ import annotations

import copy
import math
import os
from collections.abc import Callable

import torch
from tensordict import TensorDictBase
from torchrl._utils import _standardize
from torchrl.envs import RewardSum

from ..env import make_env
from ..training.models import Standardise
from ..world import summarize
from .core import STRICT_ENV, assess, solution

ACTION_KEY, LOG_PROB_KEY, VALUE_KEY = ("agents", "action"), ("agents", "action_log_prob"), ("agents", "state_value")
# the parts a run is built from, in the order the pipeline uses them
BUILT = ("make_policy", "make_critic", "make_loss", "make_buffer", "make_collector", "learn", "expand_flags")
OWN = ("gae_with_truncation", "normalise_advantage", "clipped_surrogate")
PARTS = BUILT + OWN
SETTINGS = (
    "SEED",
    "n_agents",
    "num_envs",
    "horizon",
    "minibatch_size",
    "epochs",
    "lr",
    "max_grad_norm",
    "gamma",
    "lmbda",
    "clip_epsilon",
    "entropy_coeff",
    "critic_coeff",
    "depth",
    "num_cells",
)


def trajectory_gae(gae: Callable, batch: TensorDictBase, gamma: float, lmbda: float) -> torch.Tensor:
    """Advantages [worlds, T, n_agents, 1] from ``gae``, a function of one robot's trajectory [T]
    (``gae_with_truncation``), applied to each world and robot of ``batch`` [worlds, T]. The batch
    must hold the critic's values of s and s' and the flags copied to every robot."""
    reward = batch.get(("next", "agents", "reward"))
    value, next_value = batch.get(VALUE_KEY), batch.get(("next",) + VALUE_KEY)
    terminated = batch.get(("next", "agents", "terminated"))
    truncated = batch.get(("next", "agents", "truncated"))
    out = torch.empty_like(reward)
    for w in range(reward.shape[0]):
        for i in range(reward.shape[-2]):
            at = (w, slice(None), i, 0)
            out[at] = gae(reward[at], value[at], next_value[at], terminated[at], truncated[at], gamma, lmbda)
    return out


class OwnPartsLoss:
    """``loss`` (TorchRL's ``ClipPPOLoss``) with the student's GAE, advantage normalisation and
    clipped surrogate in place of TorchRL's; what the loop body calls on a loss it has too."""

    def __init__(self, loss, actor, parts: dict[str, Callable], gamma: float, lmbda: float, clip_epsilon: float):
        self.loss, self.actor, self.parts = loss, actor, parts
        self.gamma, self.lmbda, self.clip_epsilon = gamma, lmbda, clip_epsilon
        self.critic_network_params = loss.critic_network_params
        self.target_critic_network_params = loss.target_critic_network_params

    def parameters(self):
        return self.loss.parameters()

    def value_estimator(self, batch: TensorDictBase, **params) -> TensorDictBase:
        """TorchRL's estimator for the critic's values of s and s', then the student's GAE over them."""
        self.loss.value_estimator(batch, **params)
        advantage = trajectory_gae(self.parts["gae_with_truncation"], batch, self.gamma, self.lmbda)
        batch.set("advantage", advantage)
        batch.set("value_target", advantage + batch.get(VALUE_KEY))  # the critic as it was at collection
        return batch

    def __call__(self, minibatch: TensorDictBase) -> TensorDictBase:
        parts = self.loss(minibatch)  # its critic and entropy terms, and the entropy's random draw
        log_prob = self.actor.get_dist(minibatch).log_prob(minibatch.get(ACTION_KEY))  # [frames, n_agents]
        advantage = self.parts["normalise_advantage"](minibatch.get("advantage"))
        old = minibatch.get(LOG_PROB_KEY).unsqueeze(-1)
        surrogate = self.parts["clipped_surrogate"](log_prob.unsqueeze(-1), old, advantage, self.clip_epsilon)
        parts.set("loss_objective", surrogate)
        return parts


def _env(s: dict):
    env = make_env(
        layout="corridor",
        n_agents=s["n_agents"],
        num_envs=s["num_envs"],
        seed=s["SEED"],
        max_steps=s["horizon"],
        gamma=s["gamma"],
        safety_filter=True,
    )
    env.append_transform(RewardSum(in_keys=[("agents", "reward")], out_keys=[("agents", "episode_reward")]))
    return env


def _build(s: dict, parts: dict[str, Callable], n_iters: int) -> tuple:
    """The chapter's pipeline, in the chapter's order of random draws: env, input statistics (in a
    fork of the generator), actor, critic, loss, Adam, buffer, collector."""
    torch.manual_seed(s["SEED"])
    env = _env(s)
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(s["SEED"])
        warmup = env.rollout(50, break_when_any_done=False)
    obs_norm = Standardise.fit(warmup["next", "agents", "observation"])
    state_norm = Standardise.fit(warmup["next", "state"])
    actor = parts["make_policy"](copy.deepcopy(obs_norm), env.full_action_spec_unbatched, s["depth"], s["num_cells"])
    critic = parts["make_critic"](
        "mappo", copy.deepcopy(obs_norm), copy.deepcopy(state_norm), s["n_agents"], s["depth"], s["num_cells"]
    )
    loss = parts["make_loss"](
        actor, critic, s["clip_epsilon"], s["entropy_coeff"], s["critic_coeff"], s["gamma"], s["lmbda"]
    )
    optim = torch.optim.Adam(loss.parameters(), lr=s["lr"])
    frames_per_batch = s["num_envs"] * s["horizon"]
    buffer = parts["make_buffer"](frames_per_batch, s["minibatch_size"])
    collector = parts["make_collector"](env, actor, frames_per_batch, n_iters * frames_per_batch)
    return actor, loss, optim, buffer, collector


def run_parts(settings: dict, parts: dict[str, Callable], n_iters: int, own_parts: bool = False) -> list[dict]:
    """``n_iters`` iterations of chapter 4's pipeline built from ``parts`` (names in :data:`PARTS`)
    with ``settings`` (names in :data:`SETTINGS`); with ``own_parts`` the loss is an
    :class:`OwnPartsLoss`. Returns one row per iteration: frames, mean episode reward per robot,
    success rate and the loop body's mean diagnostics."""
    actor, loss, optim, buffer, collector = _build(settings, parts, n_iters)
    training_loss = OwnPartsLoss(loss, actor, parts, settings["gamma"], settings["lmbda"], settings["clip_epsilon"])
    frames_per_batch = settings["num_envs"] * settings["horizon"]
    history = []
    for batch in collector:
        diagnostics = parts["learn"](
            batch,
            training_loss if own_parts else loss,
            optim,
            buffer,
            settings["epochs"],
            frames_per_batch // settings["minibatch_size"],
            settings["max_grad_norm"],
            collector,
        )
        done = batch["next", "done"].squeeze(-1)
        history.append(
            {
                "frames": (len(history) + 1) * frames_per_batch,
                "mean_episode_reward": batch["next", "agents", "episode_reward"][done].mean().item(),
                "success_rate": summarize(batch)["success_rate"],
                **diagnostics,
            }
        )
    collector.shutdown()
    return history


def first_difference(reference: list[dict], ours: list[dict], atol: float = 1e-5) -> str | None:
    """Where two runs' histories first differ by more than ``atol`` (iteration and quantity), or None."""
    if len(reference) != len(ours):
        return f"{len(ours)} iterations where the reference has {len(reference)}"
    for i, (a, b) in enumerate(zip(reference, ours, strict=True)):
        for key, value in a.items():
            other = b.get(key, math.nan)
            if not abs(other - value) <= atol:
                return f"iteration {i}: {key} {other:.6g} where the reference has {value:.6g}"
    return None


def first_part_that_differs(parts: dict[str, Callable]) -> str | None:
    """The first of ``parts``, in the pipeline's order, whose chapter check does not pass."""
    for name in PARTS:
        if name in parts and parts[name] is not solution(name):
            with torch.random.fork_rng(devices=[]):  # a check must not move the chapter's random stream
                result = assess(name, parts[name])
            if not result.passed:
                return f"{name} ({result.message.splitlines()[0]})"
    return None


def first_part_on_a_batch(settings: dict, parts: dict[str, Callable], atol: float = 1e-5) -> str | None:
    """The first of the student's own GAE, normalisation and surrogate that differs from TorchRL's
    by more than ``atol`` on the chapter's first batch (the reference pipeline's), or None."""
    reference = {name: solution(name) for name in PARTS}
    with torch.random.fork_rng(devices=[]):
        _, loss, _, _, collector = _build(settings, reference, 1)
        batch = next(iter(collector))
        collector.shutdown()
        n_agents = batch.get(("next", "agents", "reward")).shape[-2]
        for key in ("done", "terminated", "truncated"):
            batch.set(("next", "agents", key), reference["expand_flags"](batch.get(("next", key)), n_agents))
        with torch.no_grad():
            loss.value_estimator(batch, params=loss.critic_network_params)
            ours = trajectory_gae(parts["gae_with_truncation"], batch, settings["gamma"], settings["lmbda"])
            if not torch.allclose(ours, batch.get("advantage"), atol=atol):
                return "gae_with_truncation (on the chapter's first batch)"
            minibatch = batch.reshape(-1)[: settings["minibatch_size"]]
            advantage = _standardize(minibatch.get("advantage"), exclude_dims=(-2,))
            if not torch.allclose(parts["normalise_advantage"](minibatch.get("advantage")), advantage, atol=atol):
                return "normalise_advantage (on a minibatch of the chapter's first batch)"
            theirs = loss(minibatch).get("loss_objective")
            log_prob = loss.actor_network.get_dist(minibatch).log_prob(minibatch.get(ACTION_KEY)).unsqueeze(-1)
            old = minibatch.get(LOG_PROB_KEY).unsqueeze(-1)
            if not torch.allclose(
                parts["clipped_surrogate"](log_prob, old, advantage, settings["clip_epsilon"]), theirs, atol=atol
            ):
                return "clipped_surrogate (on a minibatch of the chapter's first batch)"
    return None


def check_own_parts(settings: dict, parts: dict[str, Callable], n_iters: int, atol: float = 1e-5) -> bool:
    """Train ``n_iters`` iterations with the student's ``parts`` (with :class:`OwnPartsLoss`) and
    with the kit's reference parts and TorchRL's loss, from the same seed, and print whether the
    runs agree to ``atol`` and, where not, the first part that differs. With
    ``MINGLE_STRICT_CHECKS=1`` a difference raises ``AssertionError``."""
    if n_iters < 1:
        raise ValueError(f"n_iters must be at least 1, got {n_iters}")
    missing = [name for name in PARTS if name not in parts]
    if missing:
        raise ValueError(f"parts lacks {missing}; it needs every one of {list(PARTS)}")
    reference = {name: solution(name) for name in PARTS}
    with torch.random.fork_rng(devices=[]):
        expected = run_parts(settings, reference, n_iters)
    with torch.random.fork_rng(devices=[]):
        got = run_parts(settings, parts, n_iters, own_parts=True)
    where = first_difference(expected, got, atol)
    if where is None:
        print(f"own parts: the run with your parts equals the reference run to {atol:g} over {n_iters} iterations.")
        return True
    culprit = (
        first_part_that_differs(parts)
        or first_part_on_a_batch(settings, parts, atol)
        or "none of the parts differs on its own: compare the loop cell with learn"
    )
    message = f"own parts: the runs differ ({where}); the first part that differs: {culprit}"
    print(message)
    if os.environ.get(STRICT_ENV, "0") == "1":
        raise AssertionError(f"strict checks: {message}")
    return False
