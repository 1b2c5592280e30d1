"""The doors-4 control (mingle/judging/control.py): the direct arm spends the curriculum
arm's frames in the curriculum's last world, and differs from it in nothing else."""

from pathlib import Path

import pytest
from omegaconf import OmegaConf

import mingle
from mingle.curriculum import Curriculum, stage_env
from mingle.judging import control, teams
from mingle.judging.harness import _flat


def _configs(tmp_path: Path, seed: int = 1):
    runs, store = tmp_path / "checkpoints", tmp_path / "checkpoints" / "teams"
    direct = mingle.config(control.direct_overrides(runs, store, seed, control.curriculum_frames()))
    template = dict(teams.RECIPES[control.TEAM])[control.LAST]
    last = mingle.config(teams.step_overrides(control.TEAM, control.LAST, template, seed, store, Path("prev.pt")))
    return direct, last, store


def test_the_frames_are_the_curriculum_steps_frames():
    # cd6-a 600k + cd6-b 540k + cd6-c 6.48M, the recipe's own budgets up to the hardest stage
    assert control.curriculum_frames() == 600_000 + 540_000 + 6_480_000


def test_the_direct_arm_trains_in_the_curriculums_last_world(tmp_path):
    direct, last, _ = _configs(tmp_path)
    curriculum = Curriculum.from_dict(OmegaConf.to_container(last.curriculum, resolve=True))
    hardest = stage_env(mingle.training.env_kwargs(last), curriculum.stages[-1])
    assert mingle.training.env_kwargs(direct) == hardest
    assert direct.curriculum.name in (None, "none") or not direct.curriculum.get("stages")


def test_the_arms_differ_only_in_where_the_frames_go(tmp_path):
    direct, last, store = _configs(tmp_path)
    a = _flat(OmegaConf.to_container(direct, resolve=True))
    b = _flat(OmegaConf.to_container(last, resolve=True))
    where = ("log.", "env.", "curriculum.", "train.init", "train.frames")
    differ = {k for k in a.keys() & b.keys() if not k.startswith(where) and a[k] != b[k]}
    assert differ == set()  # the signal, the step size, the critic and the batch are the recipe's
    assert direct.train.init == str(store / "doors-4-original" / "seed1" / "stage2" / "checkpoints" / "final.pt")
    assert direct.train.init_critic is False
    assert direct.env.horizon_as_terminal is True and direct.env.reward.distance_progress == 10.0


def test_seed_zero_starts_from_the_team_the_shipped_curriculum_started_from(tmp_path):
    runs = tmp_path / "checkpoints"
    overrides = control.direct_overrides(runs, runs / "teams", 0, 1000)
    # the earlier-signal team kept as doors-4-original's seed 0, not today's shipped doors-4
    assert (
        f"train.init={runs / 'teams' / 'doors-4-original' / 'seed0' / 'stage2' / 'checkpoints' / 'final.pt'}"
        in overrides
    )
    assert "seed=0" in overrides


def test_judging_without_finished_runs_names_them(tmp_path):
    with pytest.raises(ValueError, match="no finished run.*direct"):
        control.main(["--seed", "1", "--judge-only", "--runs", str(tmp_path)])
