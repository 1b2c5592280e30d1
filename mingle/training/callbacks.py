"""What happens around each PPO iteration, as callbacks the training loop calls.

:class:`Callback` has one method per event, each a no-op unless overridden; the loop
(:class:`mingle.training.ppo.Trainer`) calls every callback in order, the built-in ones
first. Pass your own with ``mingle.train(cfg, callbacks=[...])``: a capstone's early stop,
an extra metric, a plot every ten iterations.

=======================  =====================================================================
event                    when (what the trainer holds then)
=======================  =====================================================================
``on_setup``             once, after the task, algorithm and logger are set up
``on_stage_start``       a stage's env, loss and collector are built (once without curriculum)
``on_batch_collected``   a batch was collected, before the PPO update
``on_update_end``        after the update; ``row`` holds its losses and the episode metrics,
                         add your own columns to it
``on_iteration_end``     after ``row`` is stored in ``trainer.history``; set
                         ``trainer.stop = True`` to end training after this iteration
``on_stage_change``      the curriculum promoted the team (the transition's row)
``on_train_end``         after the final checkpoint is written
=======================  =====================================================================

>>> class StopAtSuccess(Callback):
...     def on_iteration_end(self, trainer, row):
...         trainer.stop = row.get("success_rate", 0.0) >= 0.9
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Protocol

from tensordict import TensorDictBase
from tqdm.auto import tqdm

from ..world.rewards import PENALTIES, PRICES

if TYPE_CHECKING:
    import torch
    from omegaconf import DictConfig

    from ..curriculum import Scheduler
    from ..world import MingleScenario
    from .runlog import RunLog
    from .schema import AlgoConfig, LogConfig, TrainConfig


class TrainerView(Protocol):
    """What a callback is handed: the training loop (:class:`mingle.training.ppo.Trainer`) as its
    callbacks see it. A protocol here, since the loop imports this module for the built-in ones."""

    cfg: DictConfig  # the whole configuration
    train: TrainConfig
    algo: AlgoConfig
    log: LogConfig
    frames: int  # frames collected so far
    stage: int  # the curriculum stage (0 without one)
    history: list[dict]  # one row per iteration
    stop: bool  # set True to end training after this iteration
    promoted: bool  # the curriculum promoted the team in this iteration
    scheduler: Scheduler | None  # None without a curriculum
    scenario: MingleScenario | None  # None for a world without the Mingle metrics
    loss: Any  # TorchRL's ClipPPOLoss
    optim: torch.optim.Optimizer
    run: RunLog  # the run folder
    callbacks: list[Callback]  # the built-in ones, then the user's

    def save(self, name: str, **extra: Any) -> Path: ...

    def training_state(self) -> dict: ...


class Callback:
    """Hooks of the training loop; override the ones you need."""

    def on_setup(self, trainer: TrainerView) -> None:
        pass

    def on_stage_start(self, trainer: TrainerView) -> None:
        pass

    def on_batch_collected(self, trainer: TrainerView, batch: TensorDictBase) -> None:
        pass

    def on_update_end(self, trainer: TrainerView, batch: TensorDictBase, row: dict) -> None:
        pass

    def on_iteration_end(self, trainer: TrainerView, row: dict) -> None:
        pass

    def on_stage_change(self, trainer: TrainerView, transition: dict) -> None:
        pass

    def on_train_end(self, trainer: TrainerView) -> None:
        pass


def penalty_scale(frames: int, train: TrainConfig) -> float:
    """Multiplier of the penalty terms' weights after ``frames`` frames.

    Over the first ``train.penalty_warmup`` share of training it rises linearly from
    ``train.penalty_start`` to 1: robots first learn where to go, then how to keep clear
    (full penalties from the start teach them to keep still).
    """
    warmup = train.penalty_warmup * train.frames
    if warmup <= 0 or frames >= warmup:
        return 1.0
    start = train.penalty_start
    return start + (1.0 - start) * frames / warmup


def _linear(start: float, final: float | None, frames: int, total: int) -> float:
    """``start`` throughout when ``final`` is None, else a straight line to ``final`` at ``total`` frames."""
    if final is None:
        return float(start)
    share = min(frames / total, 1.0)
    return float(start + (final - start) * share)


def learning_rate(frames: int, train: TrainConfig) -> float:
    """Adam's step size after ``frames`` frames: ``train.lr`` throughout, or, with
    ``train.lr_final`` set, a straight line from ``train.lr`` at 0 frames to ``train.lr_final``
    at ``train.frames`` (annealing steadies the last updates of a long run)."""
    return _linear(train.lr, train.lr_final, frames, train.frames)


def entropy_coeff(frames: int, train: TrainConfig) -> float:
    """The entropy bonus's weight after ``frames`` frames: ``train.entropy_coeff`` throughout,
    or, with ``train.entropy_final`` set, a straight line to it at ``train.frames`` (explore
    early, then let the policy narrow, so that its mode acts as its samples do)."""
    return _linear(train.entropy_coeff, train.entropy_final, frames, train.frames)


def price_scale(frames: int, train: TrainConfig) -> float:
    """Multiplier of the safety filter's prices (``PRICES``) after ``frames`` frames: 0 before
    ``train.price_from`` of training, then :func:`penalty_scale`. A price charged from the start
    slows a team that still meets walls and teammates at every turn; charged late, it only
    weans a team that already reaches its goals off pushing into the filter."""
    return 0.0 if frames < train.price_from * train.frames else penalty_scale(frames, train)


class PenaltyWarmup(Callback):
    """Scales the contact and proximity terms (``PENALTIES``) by :func:`penalty_scale` and the
    safety filter's prices by :func:`price_scale`."""

    def _apply(self, trainer: TrainerView) -> float:
        scale = penalty_scale(trainer.frames, trainer.train)
        if trainer.scenario is not None:
            trainer.scenario.scale_terms(PENALTIES, scale)
            if trainer.train.price_from > 0:
                trainer.scenario.scale_terms(PRICES, price_scale(trainer.frames, trainer.train))
        return scale

    def on_stage_start(self, trainer: TrainerView) -> None:
        self._apply(trainer)

    def on_update_end(self, trainer: TrainerView, batch: TensorDictBase, row: dict) -> None:
        row["penalty_scale"] = self._apply(trainer)  # for the next batch


class LearningRateSchedule(Callback):
    """Sets Adam's step size from :func:`learning_rate` before every update."""

    def on_batch_collected(self, trainer: TrainerView, batch: TensorDictBase) -> None:
        for group in trainer.optim.param_groups:
            group["lr"] = learning_rate(trainer.frames, trainer.train)

    def on_update_end(self, trainer: TrainerView, batch: TensorDictBase, row: dict) -> None:
        row["lr"] = trainer.optim.param_groups[0]["lr"]


class EntropySchedule(Callback):
    """Sets the loss's entropy weight from :func:`entropy_coeff` before every update, when
    ``train.entropy_final`` is set (otherwise the loss keeps ``train.entropy_coeff``)."""

    def on_batch_collected(self, trainer: TrainerView, batch: TensorDictBase) -> None:
        if trainer.train.entropy_final is not None:
            trainer.loss.entropy_coeff.fill_(entropy_coeff(trainer.frames, trainer.train))

    def on_update_end(self, trainer: TrainerView, batch: TensorDictBase, row: dict) -> None:
        if trainer.train.entropy_final is not None:
            row["entropy_coeff"] = float(trainer.loss.entropy_coeff)


class CurriculumSchedule(Callback):
    """Asks the curriculum's scheduler after every iteration whether to promote the team."""

    def on_update_end(self, trainer: TrainerView, batch: TensorDictBase, row: dict) -> None:
        row["stage"] = trainer.stage
        trainer.promoted = trainer.scheduler.update(row.get("success_rate", 0.0), trainer.frames)

    def on_iteration_end(self, trainer: TrainerView, row: dict) -> None:
        if trainer.promoted:
            trainer.save(f"stage{trainer.stage}.pt")
            transition = trainer.scheduler.transitions[-1]
            for callback in trainer.callbacks:
                callback.on_stage_change(trainer, transition)


class Logging(Callback):
    """``progress.csv``, TensorBoard (and W&B) rows, ``curriculum.csv`` and the progress bar."""

    def on_setup(self, trainer: TrainerView) -> None:
        progress = trainer.log.progress
        self.bar = tqdm(
            total=trainer.train.frames,
            initial=trainer.frames,  # a resumed run starts where it stopped
            unit="frames",
            disable=not progress,
            desc=trainer.run.dir.name,
        )
        self._frames = trainer.frames
        if trainer.scheduler is not None and not trainer.history:  # a resumed run's folder has its transitions
            trainer.run.transition(trainer.scheduler.transitions[0])

    def on_iteration_end(self, trainer: TrainerView, row: dict) -> None:
        trainer.run.log(row)
        self.bar.update(int(row["frames"] - getattr(self, "_frames", 0)))
        self._frames = row["frames"]
        extra = {"stage": trainer.stage} if trainer.scheduler is not None else {}
        self.bar.set_postfix(
            reward=f"{row['mean_episode_reward']:.2f}", success=f"{row.get('success_rate', math.nan):.2f}", **extra
        )

    def on_stage_change(self, trainer: TrainerView, transition: dict) -> None:
        trainer.run.transition(transition)

    def close(self) -> None:
        if hasattr(self, "bar"):
            self.bar.close()


class Checkpointing(Callback):
    """``checkpoints/latest.pt`` every ``log.checkpoint_every`` iterations (written atomically),
    with the training state :func:`mingle.training.ppo.resume` continues from."""

    def on_iteration_end(self, trainer: TrainerView, row: dict) -> None:
        every = trainer.log.checkpoint_every
        if every and len(trainer.history) % every == 0:
            trainer.save("latest.pt", resume=trainer.training_state())
