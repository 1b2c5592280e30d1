"""Speed measurements behind ``benchmarks/throughput.py``, ``gpu_throughput.py`` and
``critic_speed.py``: the simulator's agent-steps per second, a short training's frames per
second, and one PPO update's frames per second for a given critic."""

from __future__ import annotations

import tempfile
import time

import torch
import vmas
from omegaconf import DictConfig
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement

from ..training import check_config, config, make_training_env, train
from ..training.models import input_statistics
from ..training.ppo import build_learner, ppo_update


def vmas_env(scenario, n_agents: int, num_envs: int, device: str, **kwargs):
    """A reset VMAS env of ``scenario`` (a name or a scenario object), continuous actions, seed 0."""
    env = vmas.make_env(
        scenario=scenario,
        num_envs=num_envs,
        device=device,
        continuous_actions=True,
        seed=0,
        n_agents=n_agents,
        **kwargs,
    )
    env.reset()
    return env


def agent_steps_per_second(env, steps: int) -> float:
    """Agent-steps per second of ``steps`` steps under random actions, after a warm-up of 3."""
    actions = [env.get_random_actions() for _ in range(8)]
    for a in actions[:3]:  # warm-up
        env.step(a)
    start = time.perf_counter()
    for k in range(steps):
        env.step(actions[k % len(actions)])
    return env.n_agents * env.num_envs * steps / (time.perf_counter() - start)


def training_fps(device: str, num_envs: int, steps: int, minibatch: int) -> dict[str, float]:
    """The second iteration's collection and update frames/s of a two-iteration run on ``device``
    (``steps`` steps per environment and batch)."""
    batch = num_envs * steps
    with tempfile.TemporaryDirectory() as tmp:
        overrides = [f"device={device}", f"env.num_envs={num_envs}", f"train.frames_per_batch={batch}"]
        overrides += [f"train.frames={2 * batch}", f"train.minibatch_size={min(minibatch, batch)}"]
        overrides += [f"log.dir={tmp}", "log.name=run", "log.gif=false", "log.progress=false", "log.tensorboard=false"]
        last = train(config(overrides)).history[-1]
    return {"collect_fps": float(last["collect_fps"]), "train_fps": float(last["train_fps"])}


def critic_batch(cfg: DictConfig) -> tuple:
    """One batch collected by a fresh actor of ``cfg``: ``(env, obs_norm, state_norm, batch)``."""
    return timed_batch(cfg)[:4]


def timed_batch(cfg: DictConfig) -> tuple:
    """:func:`critic_batch` and the seconds its collection took (after the env and actor are built)."""
    env = make_training_env(cfg)
    obs_norm, state_norm = input_statistics(env, seed=cfg.seed)
    parts = check_config(cfg)
    actor, *_ = build_learner(env, parts.train, parts.algo, cfg.device, obs_norm, state_norm)
    collector = Collector(env, actor, frames_per_batch=cfg.train.frames_per_batch, total_frames=-1)
    start = time.perf_counter()
    batch = next(iter(collector))
    seconds = time.perf_counter() - start
    collector.shutdown()
    return env, obs_norm, state_norm, batch, seconds


class _NoCollector:  # the update asks the collector to refresh its weights; nothing to refresh here
    def update_policy_weights_(self) -> None:
        pass


def update_fps(cfg: DictConfig, env, obs_norm, state_norm, batch) -> float:
    """Frames/s of one PPO update (GAE and ``train.epochs`` passes, the loop :func:`mingle.train`
    runs) of ``cfg``'s networks on ``batch``."""
    torch.manual_seed(cfg.seed)
    parts = check_config(cfg)
    _, _, loss, optim = build_learner(env, parts.train, parts.algo, cfg.device, obs_norm, state_norm)
    buffer = ReplayBuffer(
        storage=LazyTensorStorage(cfg.train.frames_per_batch),
        sampler=SamplerWithoutReplacement(),
        batch_size=cfg.train.minibatch_size,
    )
    start = time.perf_counter()
    ppo_update(batch.clone(), loss, optim, buffer, parts.train, _NoCollector())
    return batch.numel() / (time.perf_counter() - start)
