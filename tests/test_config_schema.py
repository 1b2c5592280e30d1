"""The typed configuration (mingle/training/schema.py): each part is its dataclass, and a
misspelt key or a bad value raises one ValueError naming the key, the value and what is allowed."""

import re
from pathlib import Path

import pytest
from omegaconf import OmegaConf

import mingle
from mingle.__main__ import main
from mingle.training import check_config, make_training_env
from mingle.training.config import OLD_MINIBATCH, ORIGINAL_SIGNAL, UNTUNED
from mingle.training.schema import (
    AlgoConfig,
    CurriculumConfig,
    LogConfig,
    MingleEnvConfig,
    Parts,
    TrainConfig,
    VmasEnvConfig,
    typed,
)

ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    "override, message",
    [
        ("train.lr=abc", "train.lr must be in (0.0, 1.0], got 'abc'"),
        ("train.lr=nan", "train.lr must be in (0.0, 1.0], got nan"),
        ("train.max_grad_norm=inf", "train.max_grad_norm must be a finite number > 0.0, got inf"),
        ("train.lrr=1", "train.lrr is not an option of train; allowed: frames, init,"),
        ("+train.lrr=1", "train.lrr is not an option of train; allowed: frames, init,"),
        ("train.epochs=1.5", "train.epochs must be a positive integer <= 10000, got 1.5"),
        ("train.epochs=true", "train.epochs must be a positive integer <= 10000, got True"),
        ("env.num_envs=abc", "env.num_envs must be a positive integer <= 1000000, got 'abc'"),
        ("env.n_rays=abc", "env.n_rays must be a positive integer <= 360, got 'abc'"),
        ("log.gif=maybe", "log.gif must be true or false, got 'maybe'"),
        ("log.eval_episodes=-1", "log.eval_episodes must be an integer >= 0 and <= 1000000, got -1"),
        ("algo.activation=relu6", "algo.activation must be one of 'tanh', 'relu', 'elu', got 'relu6'"),
        ("+algo.critc=local", "algo.critc is not an option of algo"),
        ("curriculum.threshold=nan", "curriculum.threshold must be in (0, 1], got nan"),
        ("env.kind=gym", "env.kind must be one of 'mingle', 'vmas', got 'gym'"),
        ("+env.nope=1", "env.nope is not an option of the Mingle world; allowed: layout,"),
        ("+env.n_obstacles=-1", "env.n_obstacles must be an integer >= 0 or None, got -1"),
        ("seed=abc", "seed must be an integer >= 0 and <= 4294967295, got 'abc'"),
    ],
)
def test_a_bad_key_or_value_is_one_error_naming_the_key(override, message):
    with pytest.raises(ValueError, match=re.escape(message)) as caught:
        mingle.config([override])
    text = str(caught.value)
    assert "\n" not in text and "Config search path" not in text and caught.value.__cause__ is None


def test_an_unknown_choice_names_the_choices():
    with pytest.raises(ValueError, match="Could not find 'algo/dqn' Available options in 'algo': ippo mappo"):
        mingle.config(["algo=dqn"])


def test_the_command_line_reports_a_bad_configuration_without_a_traceback(capsys):
    with pytest.raises(SystemExit) as caught:
        main(["train", "algo=dqn"])
    err = capsys.readouterr().err
    assert caught.value.code == 2 and "Available options in 'algo': ippo mappo" in err and "Traceback" not in err


def test_the_parts_come_out_typed():
    cfg = mingle.config(["curriculum=default"])
    kinds = {"train": TrainConfig, "algo": AlgoConfig, "log": LogConfig, "env": MingleEnvConfig}
    for key, kind in {**kinds, "curriculum": CurriculumConfig}.items():
        assert OmegaConf.get_type(cfg[key]) is kind, key
    parts = check_config(cfg)
    assert isinstance(parts, Parts) and all(isinstance(getattr(parts, k), v) for k, v in kinds.items())
    assert parts.train.lr == cfg.train.lr and parts.curriculum.curriculum().stages[-1].name == "six-cluttered"
    tutorial = check_config(mingle.config(["+experiment=tutorial"]))
    assert isinstance(tutorial.env, VmasEnvConfig) and tutorial.env.horizon_as_terminal


def test_a_stage_is_checked_with_the_world_it_makes():
    cfg = mingle.config(["algo.critic_input=pooled"])
    cfg.curriculum = OmegaConf.create({"name": "c", "stages": [{"name": "a", "n_agent": 2}]})
    with pytest.raises(ValueError, match=re.escape("stage 'a': unknown option(s) ['n_agent']")):
        check_config(cfg)
    cfg.curriculum = OmegaConf.create({"name": "c", "stages": [{"name": "a", "n_obstacles": -2}]})
    with pytest.raises(ValueError, match=re.escape("curriculum stage 'a': env.n_obstacles must be an integer >= 0")):
        check_config(cfg)


def test_every_shipped_override_still_composes(monkeypatch):
    monkeypatch.syspath_prepend(str(ROOT / "templates" / "capstone"))  # my_terms.py: a term is tried up front
    assert mingle.config([*UNTUNED, *ORIGINAL_SIGNAL]).env.reward.distance_progress == 10.0
    for name in ("default", "student", "from_doors4"):
        assert check_config(mingle.config([f"curriculum={name}"])).curriculum.stages
    corridor = mingle.config(["+experiment=team_corridor", "algo=ippo"])
    assert corridor.env.team_reward and corridor.algo.critic == "local"
    capstone = mingle.config(["+env.reward_terms={smooth: 'my_terms:smooth_turning'}", "+env.reward={smooth: 0.05}"])
    assert capstone.env.reward.smooth == 0.05


def test_a_vmas_scenario_keeps_its_own_options():
    cfg = mingle.config(["+experiment=tutorial", "+env.lidar_range=0.5", "env.num_envs=2"])
    assert cfg.env.lidar_range == 0.5
    env = make_training_env(cfg)
    assert env.base_env._env.scenario.lidar_range == 0.5


def test_an_old_stored_config_loads():
    kept = ROOT / "benchmarks/checkpoints/teams/doors-4-original/seed0/stage2/checkpoints/final.pt"
    stored = mingle.load_checkpoint(kept)["config"]  # from before train.init_critic and env.team_reward
    assert "eval_episodes" in stored["log"] and "init_critic" not in stored["train"]
    parts = check_config(OmegaConf.create(stored))
    assert parts.log.eval_episodes == stored["log"]["eval_episodes"] and parts.train.init_critic
    assert not parts.env.team_reward and not parts.curriculum.stages
    assert typed(AlgoConfig, stored["algo"]).critic_input == stored["algo"]["critic_input"]
    for path in sorted((ROOT / "benchmarks" / "checkpoints").glob("*/*/seed0/config.yaml")):
        check_config(OmegaConf.load(path))


def test_stored_benchmark_runs_still_compare_with_their_overrides():
    from mingle.judging import harness as compare

    arms = {"tuned": [*OLD_MINIBATCH], "original": [*UNTUNED, *ORIGINAL_SIGNAL, *OLD_MINIBATCH]}  # time_to_competence
    for arm, overrides in arms.items():
        folder = ROOT / "benchmarks" / "checkpoints" / "time_to_competence" / arm / "seed0"
        if not (folder / "config.yaml").is_file():
            pytest.skip(f"no stored run in {folder}")
        args = compare.run_overrides(overrides, 0, 3_000_000, folder.parents[2], "time_to_competence", arm)
        compare.check_run(folder, args)
        with pytest.raises(ValueError, match="train.lr: "):
            compare.check_run(folder, [*args, "train.lr=1e-3"])


def test_a_direct_dataclass_is_checked_too():
    fields = OmegaConf.to_container(mingle.config().train)
    with pytest.raises(ValueError, match=re.escape("train.gamma must be in (0.0, 1.0], got 1.5")):
        TrainConfig(**{**fields, "gamma": 1.5})
    assert TrainConfig(**fields).gamma == fields["gamma"]
