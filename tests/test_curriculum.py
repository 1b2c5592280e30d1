"""Curriculum data, the promotion rule and scheduler, and training across a growing team."""

import pytest
import torch
from omegaconf import OmegaConf

import mingle
from mingle.curriculum import Curriculum, Scheduler, Stage, rolling_success_rule, stage_env
from mingle.training.models import PooledCritic, Standardise

TINY = [
    "env.layout=open",
    "env.num_envs=8",
    "env.max_steps=40",
    "train.frames_per_batch=320",
    "train.minibatch_size=160",
    "train.epochs=1",
    "algo.num_cells=16",
    "algo.critic_input=pooled",
    "log.progress=false",
    "log.gif=false",
]


def two_stage(tmp_path, frames=1280, **extra):
    cfg = mingle.config([*TINY, f"train.frames={frames}", f"log.dir={tmp_path}", "log.name=cur"])
    cfg.curriculum = OmegaConf.create(
        {
            "name": "grow",
            "threshold": 0.5,
            "window": 1,
            "min_frames": 0,
            "stages": [{"name": "one", "n_agents": 1}, {"name": "three", "n_agents": 3, "n_obstacles": 0}],
            **extra,
        }
    )
    return cfg


def test_rolling_rule_needs_the_window_the_threshold_and_the_dwell():
    c = Curriculum("c", (Stage("a"), Stage("b")), threshold=0.8, window=3, min_frames=1000)
    assert not rolling_success_rule([0.9, 0.9], 5000, c)  # fewer iterations than the window
    assert not rolling_success_rule([0.9, 0.9, 0.9], 999, c)  # dwell not served
    assert not rolling_success_rule([1.0, 0.9, 0.5], 5000, c)  # mean of the last 3 is 0.8 - 0.0667
    assert rolling_success_rule([0.0, 0.8, 0.8, 0.8], 5000, c)  # only the last 3 count


def test_scheduler_promotes_logs_and_stops_at_the_last_stage():
    c = Curriculum("c", (Stage("a"), Stage("b")), threshold=0.5, window=2, min_frames=100)
    s = Scheduler(c)
    assert [s.update(x, f) for x, f in [(0.6, 50), (0.6, 100)]] == [False, True]
    assert (s.index, s.stage.name, s.last) == (1, "b", True)
    assert s.transitions[-1] == {"stage": 1, "name": "b", "frames": 100, "reason": "rolling success 0.60"}
    assert not any(s.update(1.0, f) for f in (200, 300, 400))  # nowhere further to go


def test_stage_options_overlay_the_experiment():
    stage = Stage("s", {"n_agents": 6, "lidar_noise_std": 0.01})
    assert stage_env({"layout": "doors", "n_agents": 4, "num_envs": 10}, stage) == {
        "layout": "doors",
        "n_agents": 6,
        "num_envs": 10,
        "lidar_noise_std": 0.01,
    }


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"stages": [{"name": "a", "robots": 3}]}, "unknown option"),
        ({"threshold": 1.5, "stages": []}, "threshold must be in"),
        ({"window": 0, "stages": []}, "window must be"),
        ({"min_frames": -1, "stages": []}, "min_frames must be"),
        ({"stages": [{"name": "a"}, {"name": "a"}]}, "unique"),
        ({"promote": 1}, "unknown curriculum key"),
    ],
)
def test_bad_curricula_are_named(data, message):
    with pytest.raises(ValueError, match=message):
        Curriculum.from_dict(data)


def test_default_curriculum_ends_on_the_hardest_stage():
    cfg = mingle.config(["curriculum=default"])
    assert cfg.algo.critic_input == "pooled"
    last = cfg.curriculum.stages[-1]
    assert (last.layout, last.n_agents, last.n_obstacles) == ("doors_clutter", 6, 2)
    for stage in cfg.curriculum.stages:  # every stage builds
        options = {k: v for k, v in stage.items() if k != "name"}
        mingle.make_env(num_envs=1, **{**mingle.training.env_kwargs(cfg), **options})


def _pooled(n_agents: int, n_obstacles: int):
    algo = OmegaConf.create({"activation": "tanh", "num_cells": 8, "depth": 1})
    env = mingle.make_env(layout="doors_clutter", n_agents=n_agents, n_obstacles=n_obstacles, num_envs=4, seed=0)
    sc = mingle.scenario_of(env)
    world = {
        "door_centres": sc.doors.centres(),
        "barrier_centres": sc.barriers.centres(),
        "half_size": sc.layout.half_size,
    }
    obs_dim = env.observation_spec["agents", "observation"].shape[-1]
    return PooledCritic(obs_dim, sc.state_parts(), algo, Standardise.identity(obs_dim), None, world, "cpu"), env, sc


def test_pooled_critic_is_permutation_equivariant_and_any_size():
    critic, env, sc = _pooled(3, 1)
    td = env.reset()
    obs, state = td["agents", "observation"], td["state"]
    perm = torch.tensor([2, 0, 1])
    robots = sc.state_layout()["robots"]
    swapped = state.clone()
    swapped[:, robots] = state[:, robots].view(4, 3, 8)[:, perm].reshape(4, 24)
    assert torch.allclose(critic(obs, state)[:, perm], critic(obs[:, perm], swapped), atol=1e-6)
    # the same weights read a world with twice the robots and more obstacles
    bigger, env, _ = _pooled(6, 2)
    bigger.load_state_dict(critic.state_dict())
    td = env.reset()
    assert bigger(td["agents", "observation"], td["state"]).shape == (4, 6, 1)


def test_training_grows_the_team_and_carries_the_weights(tmp_path):
    seen = []

    def rule(success, frames_in_stage, curriculum):
        seen.append(frames_in_stage)
        return frames_in_stage >= 640  # promote after two iterations

    result = mingle.train(two_stage(tmp_path), promotion_rule=rule)
    assert [h["stage"] for h in result.history] == [0, 0, 1, 1]
    assert seen == [320, 640]  # the rule is not asked again on the last stage
    assert [t["name"] for t in result.transitions] == ["one", "three"]
    rows = (result.run_dir / "curriculum.csv").read_text().splitlines()
    assert rows[0] == "stage,name,frames,reason" and rows[2].startswith("1,three,640,")
    at_promotion = torch.load(result.run_dir / "checkpoints" / "stage0.pt", weights_only=True)
    assert at_promotion["env_kwargs"]["n_agents"] == 1
    final = mingle.load_checkpoint(result.checkpoint)
    assert final["env_kwargs"]["n_agents"] == 3 and final["curriculum"] == result.transitions
    # the policy trained with one robot, then three, drives the last stage's three
    env = mingle.make_env(num_envs=2, **final["env_kwargs"])
    assert mingle.load_policy(result.checkpoint, env=env)(env.reset())["agents", "action"].shape == (2, 3, 2)


def test_promotion_carries_weights_unchanged(tmp_path):
    # lr ~ 0: the weights after the promotion must equal those saved at it
    cfg = two_stage(tmp_path, frames=960)
    cfg.train.lr = 1e-12
    result = mingle.train(cfg, promotion_rule=lambda s, f, c: f >= 320)
    before = torch.load(result.run_dir / "checkpoints" / "stage0.pt", weights_only=True)["actor"]
    after = mingle.load_checkpoint(result.checkpoint)["actor"]
    assert before.keys() == after.keys()
    assert all(torch.allclose(before[k], after[k], atol=1e-6) for k in before)


def test_a_growing_team_needs_a_count_free_critic(tmp_path):
    cfg = two_stage(tmp_path)
    cfg.algo.critic_input = "state"
    with pytest.raises(ValueError, match="set algo.critic_input=pooled"):
        mingle.train(cfg)


def test_command_line_accepts_curriculum_default():
    cfg = mingle.config(["curriculum=default", "train.frames=60000"])
    assert cfg.curriculum.name == "default" and len(cfg.curriculum.stages) == 3
