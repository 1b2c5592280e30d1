"""MAPPO / IPPO training from TorchRL's parts: ``Collector``, ``ReplayBuffer``,
``MAPPOLoss`` / ``IPPOLoss`` (PPO-Clip with multi-agent GAE) and its loggers.

One iteration: collect ``frames_per_batch`` team frames with the current policy, compute
advantages with GAE, run ``epochs`` passes of minibatch gradient steps, log, checkpoint.
"""

from __future__ import annotations

import copy
import json
import math
import time
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import torch
from omegaconf import DictConfig, OmegaConf
from tensordict import TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement
from torchrl.envs import EnvBase
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.modules import PopArtValueNorm
from torchrl.objectives.multiagent import IPPOLoss, MAPPOLoss

from ..adapter import world_kind
from ..curriculum import PromotionRule, Scheduler, stage_env
from ..env import scenario_of
from ..files import write_text
from ..world.metrics import summarize
from .callbacks import (
    Callback,
    Checkpointing,
    CurriculumSchedule,
    EntropySchedule,
    LearningRateSchedule,
    Logging,
    PenaltyWarmup,
    learning_rate,
    penalty_scale,
)
from .checkpoints import load_checkpoint, save_checkpoint
from .config import check_config, make_training_env
from .evaluation import EVAL_SEED, evaluate_checkpoint, json_safe
from .models import ACTION_KEY, LOG_PROB_KEY, OBS_KEY, VALUE_KEY, input_statistics, make_actor, make_critic
from .runlog import RunLog, plot_history
from .schema import AlgoConfig, Parts, TrainConfig

__all__ = ["Callback", "TrainResult", "Trainer", "learning_rate", "penalty_scale", "resume", "train"]


@dataclass
class TrainResult:
    """What :func:`train` hands back."""

    policy: torch.nn.Module
    critic: torch.nn.Module
    run_dir: Path
    checkpoint: Path
    history: list[dict] = field(default_factory=list)
    transitions: list[dict] = field(default_factory=list)  # curriculum stage changes


def _run_name(cfg: DictConfig) -> str:
    if cfg.log.name:
        return str(cfg.log.name)
    world = world_kind(cfg.env).label(cfg.env)
    return f"{world}-{cfg.algo.name}-seed{cfg.seed}-{datetime.now():%Y%m%d-%H%M%S}"


def _episode_metrics(batch: TensorDictBase, env: DictConfig, horizon: int | None, options: dict) -> dict[str, float]:
    """World metrics of the episodes in a batch of the world the ``env`` part configures
    (``options``: :func:`mingle.summarize`'s thresholds); exact when the batch holds whole episodes."""
    done = batch["next", "done"]
    out = {"mean_episode_reward": float("nan")}
    if done.any():
        out["mean_episode_reward"] = batch["next", "agents", "episode_reward"][done.squeeze(-1)].mean().item()
    if not world_kind(env).world_metrics:
        return out
    info = batch["next", "agents", "info"]
    episodes = done.sum().item()
    for key in info.keys():  # each reward term's return per robot and episode, as logged by the world
        if isinstance(key, str) and key.startswith("reward_"):
            total = info[key].sum().item()
            out[f"return_{key[7:]}"] = total / (episodes * info[key].shape[-2]) if episodes else math.nan
    b, t = batch.batch_size
    if horizon and t % horizon == 0 and not env.get("terminate_on_success", False):
        batch = batch.reshape(b, t // horizon, horizon).flatten(0, 1)  # whole, aligned episodes
    return {**out, **summarize(batch, **options)}


def build_learner(env: EnvBase, t: TrainConfig, algo: AlgoConfig, device: torch.device, obs_norm, state_norm):
    """Actor, critic, PPO loss and optimiser for ``env``, as the ``train`` and ``algo`` parts
    configure them (``obs_norm``, ``state_norm``: the inputs' standardisers, or None)."""
    device = torch.device(device)
    actor = make_actor(env, algo, copy.deepcopy(obs_norm))
    critic = make_critic(env, algo, copy.deepcopy(obs_norm), state_norm)
    loss_cls = MAPPOLoss if algo.critic == "centralised" else IPPOLoss
    loss = loss_cls(
        actor,
        critic,
        clip_epsilon=t.clip_epsilon,
        entropy_coeff=t.entropy_coeff,
        critic_coeff=t.critic_coeff,
        normalize_advantage=t.normalize_advantage,
        value_norm=PopArtValueNorm(shape=1, device=device) if algo.value_norm else None,
        loss_critic_type=t.critic_loss,
    )
    loss.set_keys(
        reward=("agents", "reward"),
        action=ACTION_KEY,
        sample_log_prob=LOG_PROB_KEY,
        value=VALUE_KEY,
        done=("agents", "done"),
        terminated=("agents", "terminated"),
    )
    loss.make_value_estimator(gamma=t.gamma, lmbda=t.lmbda)
    return actor, critic, loss, torch.optim.Adam(loss.parameters(), lr=t.lr)


def _stages(cfg: DictConfig, parts: Parts) -> tuple[list[DictConfig], Scheduler | None]:
    """One config per stage (the experiment's own when there is no curriculum)."""
    if not parts.curriculum.stages:  # check_config has refused stages for a world without them
        return [cfg], None
    curriculum, algo = parts.curriculum.curriculum(), parts.algo
    counts = {s.env.get("n_agents", parts.env.n_agents) for s in curriculum.stages}
    if len(counts) > 1 and algo.critic == "centralised" and algo.critic_input != "pooled":
        raise ValueError(
            f"curriculum {curriculum.name!r} changes the number of robots {sorted(counts)}, but "
            f"algo.critic_input={algo.critic_input!r} fixes it: set algo.critic_input=pooled"
        )
    out = []
    for stage in curriculum.stages:
        scfg = cfg.copy()
        scfg.env = OmegaConf.create(stage_env(OmegaConf.to_container(cfg.env, resolve=True), stage))
        out.append(scfg)
    return out, Scheduler(curriculum)


class Trainer:
    """MAPPO / IPPO training as a setup chain and a loop with callbacks.

    ``_setup()`` runs ``_setup_task`` (the stages and the first world), ``_setup_algorithm``
    (input statistics, actor, critic, loss, optimiser, and the weights of ``train.init``) and
    ``_setup_logger`` (the run folder); each stage then gets ``_setup_collector`` (its world,
    its loss rebuilt around the carried weights, a replay buffer and a collector). Every
    iteration calls the callbacks (:mod:`mingle.training.callbacks`): the built-in step-size
    and entropy schedules, penalty warm-up, curriculum, logging and checkpointing, then the user's own.
    Callbacks read the typed parts (:mod:`mingle.training.schema`) as ``trainer.train``,
    ``trainer.algo`` and ``trainer.log``, the whole configuration as ``trainer.cfg``.
    """

    def __init__(
        self,
        cfg: DictConfig,
        callbacks=(),
        promotion_rule: PromotionRule | None = None,
        resume_from: dict | None = None,
    ) -> None:
        """``resume_from``: the ``"resume"`` entry of an interrupted run's ``latest.pt`` (see :func:`resume`)."""
        self.cfg, self.parts = cfg, check_config(cfg)  # the typed parts: train, algo, log, env, curriculum
        self.resume_from = resume_from
        self.train, self.algo, self.log = self.parts.train, self.parts.algo, self.parts.log
        self.device = torch.device(cfg.device)
        self.promotion_rule, self.user_callbacks = promotion_rule, list(callbacks)
        self.frames, self.stage, self.history = 0, 0, []
        self.collector, self.promoted, self.stop = None, False, False
        self.prior_frames, self.prior_seconds, self.lineage = 0, 0.0, []

    # ------------------------------------------------------------------ setup chain
    def _setup(self) -> None:
        torch.manual_seed(self.cfg.seed)
        self._setup_task()
        self._setup_algorithm()
        if self.resume_from is not None:
            self._restore(self.resume_from)
        self._setup_logger()
        self.callbacks = self._default_callbacks() + self.user_callbacks
        for callback in self.callbacks:
            callback.on_setup(self)

    def _setup_task(self) -> None:
        self.stage_cfgs, self.scheduler = _stages(self.cfg, self.parts)
        if self.scheduler is not None and self.promotion_rule is not None:
            self.scheduler.rule = self.promotion_rule
        self.scfg = self.stage_cfgs[0]
        self.world = world_kind(self.scfg.env)  # what the trainer asks of this kind of world (every stage's)
        self.env = make_training_env(self.scfg)

    def _setup_algorithm(self) -> None:
        self.obs_norm = self.state_norm = None
        if self.algo.normalise_obs:
            self.obs_norm, self.state_norm = input_statistics(self.env, seed=self.cfg.seed)
        self.actor, self.critic, self.loss, self.optim = self._build()
        if self.train.init:
            self._load_init(self.train.init)

    def _load_init(self, path) -> None:
        """Continue from a checkpoint: its weights and its input statistics."""
        start = load_checkpoint(path)
        earlier = start.get("history") or [{}]
        self.prior_frames = start.get("frames_total", start.get("frames", 0))
        self.prior_seconds = start.get("seconds_total", earlier[-1].get("seconds", 0.0))
        self.lineage = continued_runs(start)
        if start["obs_dim"] != self.env.observation_spec[OBS_KEY].shape[-1]:
            raise ValueError(f"train.init {path}: observation size {start['obs_dim']} does not fit this world")
        self.actor.load_state_dict(start["actor"])
        if self.train.init_critic:
            try:
                self.critic.load_state_dict(start["critic"])
            except RuntimeError as err:
                raise ValueError(
                    f"train.init {path}: its critic does not fit algo.critic_input={self.algo.critic_input!r}; "
                    "set train.init_critic=false to start the critic afresh"
                ) from err

    def _restore(self, state: dict) -> None:
        """Take up an interrupted run where its last ``latest.pt`` left it: frames, history,
        curriculum stage, the weights with the loss's own state, Adam's moments and torch's RNG.
        The worlds are seeded afresh (``seed`` + iterations done), so the episodes after the
        resume point differ from those an uninterrupted run would have met."""
        self.frames, self.history = int(state["frames"]), [dict(row) for row in state["history"]]
        if self.scheduler is not None:
            saved = state["scheduler"]
            self.scheduler.index, self.scheduler.stage_start = int(saved["index"]), int(saved["stage_start"])
            self.scheduler.success = [float(v) for v in saved["success"]]
            self.scheduler.transitions = [dict(t) for t in saved["transitions"]]
            self.stage = self.scheduler.index
        self.scfg = self.stage_cfgs[self.stage]
        self.env = make_training_env(self.scfg, seed=int(self.cfg.seed) + len(self.history))
        self.actor, self.critic, self.loss, self.optim = self._build()
        self.loss.load_state_dict(state["loss"])
        self.optim.load_state_dict(state["optim"])
        torch.set_rng_state(state["rng"])

    def _build(self):
        """Actor, critic, loss and optimiser for the current world, around the input statistics."""
        return build_learner(self.env, self.train, self.algo, self.device, self.obs_norm, self.state_norm)

    def training_state(self) -> dict:
        """What :meth:`_restore` needs to continue this run (``latest.pt`` keeps it under ``"resume"``)."""
        scheduler = None
        if self.scheduler is not None:
            s = self.scheduler
            scheduler = {"index": s.index, "stage_start": s.stage_start, "success": s.success}
            scheduler["transitions"] = s.transitions
        return {
            "frames": self.frames,
            "history": self.history,
            "scheduler": scheduler,
            "loss": self.loss.state_dict(),
            "optim": self.optim.state_dict(),
            "rng": torch.get_rng_state(),
        }

    def _setup_logger(self) -> None:
        folder = Path(self.log.dir) / _run_name(self.cfg)  # before the collector: a failing logger leaves nothing open
        done = self.resume_from is not None
        self.run = RunLog(
            folder,
            self.log,
            OmegaConf.to_yaml(self.cfg, resolve=True),
            rows=self.history if done else (),
            transitions=self.scheduler.transitions if done and self.scheduler is not None else (),
        )

    def _default_callbacks(self) -> list[Callback]:
        self.logging = Logging()
        out: list[Callback] = [LearningRateSchedule(), EntropySchedule(), PenaltyWarmup()]
        if self.scheduler is not None:
            out.append(CurriculumSchedule())
        return [*out, self.logging, Checkpointing()]

    def _setup_collector(self) -> None:
        """The current stage's world, its loss around the carried weights, buffer and collector."""
        self.scfg = scfg = self.stage_cfgs[self.stage]
        if self.collector is not None:  # promoted: a new world, the same weights
            self.env = make_training_env(scfg)
            state = self.loss.state_dict(), self.optim.state_dict()
            self.actor, self.critic, self.loss, self.optim = self._build()
            self.loss.load_state_dict(state[0])
            self.optim.load_state_dict(state[1])
        self.scenario = scenario_of(self.env) if self.world.world_metrics else None  # for the penalty warm-up
        self.horizon = self.world.horizon(self.env)
        self.metrics = self.world.metric_options(self.env)  # the world's own thresholds
        self.env_kwargs = self.world.record(scfg.env)
        self.obs_dim = self.env.observation_spec[OBS_KEY].shape[-1]
        for callback in self.callbacks:
            callback.on_stage_start(self)
        self.buffer = ReplayBuffer(  # per stage: its storage takes the shape of the first batch
            storage=LazyTensorStorage(self.train.frames_per_batch, device=self.device),
            sampler=SamplerWithoutReplacement(),
            batch_size=self.train.minibatch_size,
        )
        self.collector = Collector(
            self.env,
            self.actor,
            frames_per_batch=self.train.frames_per_batch,
            total_frames=self.train.frames - self.frames,
            device=self.device,
            storing_device=self.device,
            exploration_type=ExplorationType.RANDOM,
            auto_register_policy_transforms=False,  # the policy is memoryless: it needs no extra transforms
        )

    # ------------------------------------------------------------------ the loop
    def save(self, name: str, **extra) -> Path:
        """A checkpoint of the current stage's world, weights and frame count."""
        if self.lineage:
            extra["lineage"] = self.lineage
        path = self.run.dir / "checkpoints" / name
        return save_checkpoint(
            path, self.scfg, self.actor, self.critic, self.env_kwargs, self.obs_dim, frames=self.frames, **extra
        )

    def _iteration(self, batch: TensorDictBase, collect_fps: float) -> None:
        for callback in self.callbacks:
            callback.on_batch_collected(self, batch)
        update = ppo_update(batch, self.loss, self.optim, self.buffer, self.train, self.collector)
        self.frames += batch.numel()
        row = {"iteration": len(self.history), "frames": self.frames, "seconds": time.perf_counter() - self.start}
        metrics = _episode_metrics(batch, self.scfg.env, self.horizon, self.metrics)
        row.update(collect_fps=collect_fps, **update, **metrics)
        for callback in self.callbacks:
            callback.on_update_end(self, batch, row)
        self.history.append(row)
        for callback in self.callbacks:
            callback.on_iteration_end(self, row)

    def _run_stage(self) -> None:
        self.promoted = False
        tick = time.perf_counter()
        for batch in self.collector:
            self._iteration(batch, batch.numel() / (time.perf_counter() - tick))
            if self.promoted or self.stop:
                break
            tick = time.perf_counter()
        self.collector.shutdown()

    def fit(self) -> TrainResult:
        """Set up, train to ``train.frames`` (or until a callback stops it), save and report."""
        self._setup()
        self.start = time.perf_counter() - (self.history[-1]["seconds"] if self.history else 0.0)
        try:
            while self.frames < self.train.frames:
                self._setup_collector()
                self._run_stage()
                if not self.promoted or self.stop:
                    break
                self.stage = self.scheduler.index
        finally:
            self.logging.close()
            if self.collector is not None:
                self.collector.shutdown()
            self.run.close()
        return self._finish()

    def _finish(self) -> TrainResult:
        seconds = self.history[-1]["seconds"] if self.history else 0.0
        extra = {"curriculum": self.scheduler.transitions} if self.scheduler is not None else {}
        checkpoint = self.save(
            "final.pt",
            history=self.history,
            frames_total=self.prior_frames + self.frames,  # including the runs this one continued
            seconds_total=self.prior_seconds + seconds,
            **extra,
        )
        plot_history(self.history, self.run.dir / "learning_curves.png", title=self.run.dir.name)
        if self.log.eval_episodes and self.world.world_metrics:
            final_evaluation(checkpoint, self.log.eval_episodes, self.run.dir / "evaluation.json")
        if self.log.gif and self.world.renders:
            _final_gif(self.scfg, self.actor, self.run.dir / "final.gif", self.log.gif_steps or self.horizon)
        for callback in self.callbacks:
            callback.on_train_end(self)
        transitions = extra.get("curriculum", [])
        return TrainResult(self.actor, self.critic, self.run.dir, checkpoint, self.history, transitions)


def resume(run_dir: str | Path, promotion_rule: PromotionRule | None = None, callbacks=()) -> TrainResult:
    """Continue an interrupted run in ``run_dir`` from its ``checkpoints/latest.pt`` to its
    ``train.frames``, with the configuration in its ``config.yaml``; the folder's
    ``progress.csv`` and ``curriculum.csv`` go on from that checkpoint's rows.

    Raises ``ValueError`` when the run has finished, has no ``latest.pt``, or its ``latest.pt``
    holds no training state (an older kit's; continue those with ``train.init``).
    ``python -m mingle train --resume RUN_DIR`` does the same.
    """
    run_dir = Path(run_dir)
    latest = run_dir / "checkpoints" / "latest.pt"
    if (run_dir / "checkpoints" / "final.pt").is_file():
        raise ValueError(f"run_dir {run_dir} has finished (checkpoints/final.pt): there is nothing to resume")
    if not latest.is_file() or not (run_dir / "config.yaml").is_file():
        raise ValueError(f"run_dir {run_dir} has no checkpoints/latest.pt and config.yaml to resume from")
    state = load_checkpoint(latest).get("resume")
    if state is None:
        raise ValueError(f"{latest} holds no training state (an older kit wrote it): continue with train.init={latest}")
    cfg = OmegaConf.load(run_dir / "config.yaml")
    world_kind(cfg.env).upgrade(cfg.env, cfg.train.gamma)  # a folder an older kit wrote
    cfg.log.dir, cfg.log.name = str(run_dir.parent), run_dir.name  # wherever the folder lies now
    return Trainer(cfg, callbacks=callbacks, promotion_rule=promotion_rule, resume_from=state).fit()


def train(cfg: DictConfig, promotion_rule: PromotionRule | None = None, callbacks=()) -> TrainResult:
    """Train a team as configured (see :func:`mingle.config`) and write a run folder.

    The folder ``<log.dir>/<name>`` holds ``config.yaml``, ``progress.csv``, TensorBoard
    scalars, ``checkpoints/``, ``learning_curves.png`` and ``final.gif``; with a curriculum
    also ``curriculum.csv``, one row per stage transition. ``promotion_rule`` replaces the
    curriculum's default rule (see :func:`mingle.curriculum.rolling_success_rule`);
    ``callbacks`` (:class:`mingle.training.callbacks.Callback`) run after the built-in ones.

    >>> import mingle
    >>> cfg = mingle.config(["env.layout=open", "env.n_agents=1", "env.num_envs=4", "env.max_steps=20",
    ...     "train.frames=160", "train.frames_per_batch=80", "train.minibatch_size=40", "train.epochs=1",
    ...     "log.progress=false", "log.gif=false", "log.tensorboard=false", "log.dir=/tmp/mingle-doctest"])
    >>> result = mingle.train(cfg)
    >>> [row["frames"] for row in result.history]
    [80, 160]

    Defined in chapter 5 (CTDE).
    """
    return Trainer(cfg, callbacks=callbacks, promotion_rule=promotion_rule).fit()


def final_evaluation(checkpoint: Path, episodes: int, path: Path) -> dict:
    """``log.eval_episodes``: the final policy on ``episodes`` unseen episodes (seeds from
    :data:`~mingle.training.evaluation.EVAL_SEED`) of its last world, by the mode and sampled,
    written to ``path`` as JSON."""
    kwargs = load_checkpoint(checkpoint)["env_kwargs"]
    out = {"episodes": episodes, "seed": EVAL_SEED, "world": kwargs}
    out |= evaluate_checkpoint(checkpoint, episodes, world=kwargs, actions=("mode", "sampled"))
    write_text(path, json.dumps(json_safe(out), indent=1, default=float) + "\n")  # NaN: null
    return out


def continued_runs(start: dict) -> list[dict]:
    """The runs behind checkpoint ``start``, oldest first, each as ``{"name", "frames",
    "history", "curriculum"}``: its own ``"lineage"`` followed by itself. A run that continues
    ``start`` stores this under ``"lineage"``, so a chain of runs keeps every learning curve."""
    own = {
        "name": start.get("config", {}).get("log", {}).get("name") or "",
        "frames": start.get("frames", 0),
        "history": start.get("history", []),
        "curriculum": start.get("curriculum", []),
    }
    return [*start.get("lineage", []), own]


def expand_team_flags(batch: TensorDictBase, shape: torch.Size) -> TensorDictBase:
    """Copy the team's ``done``/``terminated``/``truncated`` [*B, 1] to each robot, [*B, N, 1],
    where the multi-agent loss reads them: GAE stops at ``done`` and bootstraps from
    V(s') there unless ``terminated`` (a time limit is done but not terminated)."""
    for key in ("done", "terminated", "truncated"):
        if ("next", key) in batch.keys(True):
            batch.set(("next", "agents", key), batch.get(("next", key)).unsqueeze(-1).expand(shape))
    return batch


DIAGNOSTICS = ("kl_approx", "clip_fraction", "explained_variance")  # as TorchRL's and CleanRL's PPO log them


def ppo_update(batch, loss, optim, buffer, train: TrainConfig, collector) -> dict[str, float]:
    """GAE and ``train.epochs`` passes of minibatch PPO steps on one batch: mean losses,
    diagnostics (approximate KL, clip fraction, the critic's explained variance, the gradient
    norm before clipping) and speed."""
    tick = time.perf_counter()
    expand_team_flags(batch, batch.get_item_shape(("next", "agents", "reward")))
    with torch.no_grad():
        loss.value_estimator(batch, params=loss.critic_network_params, target_params=loss.target_critic_network_params)
    buffer.extend(batch.reshape(-1))
    keys = ("loss_objective", "loss_critic", "loss_entropy", "entropy", *DIAGNOSTICS)
    sums = dict.fromkeys((*keys, "grad_norm"), 0.0)
    steps = 0
    for _ in range(train.epochs):
        for _ in range(train.frames_per_batch // train.minibatch_size):
            parts = loss(buffer.sample())
            # a term whose coefficient is 0 (train.critic_coeff=0, entropy_coeff=0) is left out by TorchRL
            total = sum(parts[k] for k in ("loss_objective", "loss_critic", "loss_entropy") if k in parts.keys())
            total.backward()
            sums["grad_norm"] += float(torch.nn.utils.clip_grad_norm_(loss.parameters(), train.max_grad_norm))
            optim.step()
            optim.zero_grad()
            for k in keys:
                sums[k] += parts[k].mean().item() if k in parts.keys() else math.nan  # some are per robot
            steps += 1
    collector.update_policy_weights_()
    train_s = time.perf_counter() - tick
    return {"train_fps": batch.numel() / train_s, **{k: v / steps for k, v in sums.items()}}


def _final_gif(cfg: DictConfig, actor, path: Path, steps: int) -> None:
    from ..render import render_rollout

    env = make_training_env(cfg, num_envs=1, seed=cfg.seed + 1)
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        render_rollout(env, policy=actor, steps=steps, path=path, show_lidar=False)
