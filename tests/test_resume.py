"""Resuming an interrupted run (mingle.resume, python -m mingle train --resume): it goes on
from latest.pt with the optimiser's state, its logs hold each iteration once, a curriculum keeps
its stage, and what cannot be resumed is refused by name."""

import csv
import shutil
from pathlib import Path

import pytest
import torch

import mingle
from mingle.__main__ import main as cli
from mingle.training.callbacks import Callback

TINY = [
    "env.layout=open",
    "env.n_agents=2",
    "env.num_envs=4",
    "env.max_steps=20",
    "train.frames=480",  # 6 iterations of 80 frames
    "train.frames_per_batch=80",
    "train.minibatch_size=40",  # 2 gradient steps per epoch
    "train.epochs=1",
    "log.checkpoint_every=2",
    "log.progress=false",
    "log.gif=false",
    "log.tensorboard=false",
]


class Interrupt(Callback):
    """Stops the process (as a killed session would) once ``after`` iterations are logged."""

    def __init__(self, after: int) -> None:
        self.after = after

    def on_iteration_end(self, trainer, row) -> None:
        if len(trainer.history) == self.after:
            raise KeyboardInterrupt


def interrupted(tmp_path: Path, name: str, after: int) -> Path:
    cfg = mingle.config([*TINY, f"log.dir={tmp_path}", f"log.name={name}"])
    with pytest.raises(KeyboardInterrupt):
        mingle.train(cfg, callbacks=[Interrupt(after)])
    return tmp_path / name


def rows(run_dir) -> list[dict]:
    with open(run_dir / "progress.csv") as f:
        return list(csv.DictReader(f))


def test_a_resumed_run_finishes_with_each_iteration_logged_once(tmp_path):
    run = interrupted(tmp_path, "run", after=5)  # latest.pt holds 4 iterations; the 5th is lost
    before = rows(run)
    assert len(before) == 5 and not (run / "checkpoints" / "final.pt").exists()
    result = mingle.resume(run)
    assert [r["frames"] for r in result.history] == [80, 160, 240, 320, 400, 480]
    after = rows(run)
    assert [int(float(r["frames"])) for r in after] == [80, 160, 240, 320, 400, 480]
    assert after[:4] == before[:4]  # the checkpointed iterations, unchanged
    final = mingle.load_checkpoint(run / "checkpoints" / "final.pt")
    assert final["frames_total"] == 480
    seconds = [float(r["seconds"]) for r in after]
    assert seconds == sorted(seconds)  # the clock goes on from the checkpoint


def test_adams_state_is_carried_over(tmp_path):
    run = interrupted(tmp_path, "run", after=3)  # latest.pt at 2 iterations = 4 gradient steps
    mingle.resume(run)
    state = mingle.load_checkpoint(run / "checkpoints" / "latest.pt")["resume"]["optim"]["state"]
    steps = {float(s["step"]) for s in state.values()}
    assert steps == {12.0}  # 6 iterations x 2 minibatches: a fresh Adam would count 8


def test_the_same_checkpoint_resumes_to_the_same_numbers(tmp_path):
    run = interrupted(tmp_path, "a", after=2)
    shutil.copytree(run, tmp_path / "b")
    first, second = mingle.resume(run), mingle.resume(tmp_path / "b")
    assert [r["mean_episode_reward"] for r in first.history] == [r["mean_episode_reward"] for r in second.history]
    for key, value in first.policy.state_dict().items():
        assert torch.equal(value, second.policy.state_dict()[key])


def test_a_curriculum_keeps_its_stage_and_transitions(tmp_path):
    def after_two_batches(success, frames_in_stage, curriculum) -> bool:
        return frames_in_stage >= 160

    # the command line's batch settings win over the curriculum's; the 4th iteration both
    # promotes and writes latest.pt, the case where the stage must come from the scheduler
    cfg = mingle.config(["curriculum=default", *TINY, f"log.dir={tmp_path}", "log.name=cur"])
    with pytest.raises(KeyboardInterrupt):
        mingle.train(cfg, promotion_rule=after_two_batches, callbacks=[Interrupt(5)])
    result = mingle.resume(tmp_path / "cur", promotion_rule=after_two_batches)
    assert [t["frames"] for t in result.transitions] == [0, 160, 320]
    with open(tmp_path / "cur" / "curriculum.csv") as f:
        assert [int(r["frames"]) for r in csv.DictReader(f)] == [0, 160, 320]
    assert [int(r["stage"]) for r in rows(tmp_path / "cur")] == [0, 0, 1, 1, 2, 2]


def test_the_command_line_resumes(tmp_path, capsys):
    run = interrupted(tmp_path, "run", after=3)
    assert cli(["train", "--resume", str(run)]) == 0
    assert "480 frames" in capsys.readouterr().out
    assert (run / "checkpoints" / "final.pt").is_file()


def test_what_cannot_be_resumed_is_refused(tmp_path):
    with pytest.raises(ValueError, match="no checkpoints/latest.pt"):
        mingle.resume(tmp_path)
    run = interrupted(tmp_path, "run", after=3)
    mingle.resume(run)
    with pytest.raises(ValueError, match="has finished"):
        mingle.resume(run)
    old = interrupted(tmp_path, "old", after=3)
    data = mingle.load_checkpoint(old / "checkpoints" / "latest.pt")
    del data["resume"]
    torch.save(data, old / "checkpoints" / "latest.pt")
    with pytest.raises(ValueError, match="train.init="):
        mingle.resume(old)
    with pytest.raises(SystemExit):
        cli(["train", "--resume", str(old), "seed=3"])
