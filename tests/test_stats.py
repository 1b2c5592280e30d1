"""Confidence intervals, per-episode metrics and the gallery that replays measured episodes."""

import math

import pytest
import torch
from PIL import Image

import mingle
from mingle.training.stats import Interval, bootstrap_ci, t_critical, t_interval

from helpers import hand_rollout


# ---------------------------------------------------------------- t critical values and intervals
def test_t_critical_matches_closed_forms_and_tables():
    c = 0.95
    assert t_critical(c, 1) == pytest.approx(math.tan(math.pi * c / 2), rel=1e-9)  # Cauchy
    assert t_critical(c, 2) == pytest.approx(c * math.sqrt(2 / (1 - c**2)), rel=1e-9)  # t / sqrt(t^2 + 2) = c
    table = {(0.95, 4): 2.7764, (0.95, 9): 2.2622, (0.95, 29): 2.0452, (0.99, 5): 4.0321, (0.90, 10): 1.8125}
    for (conf, dof), value in table.items():
        assert t_critical(conf, dof) == pytest.approx(value, abs=1e-4)
    assert t_critical(0.95, 10**8) == pytest.approx(1.959964, abs=1e-5)  # the normal's quantile
    assert t_critical(0.95, 3) > t_critical(0.95, 30) > t_critical(0.90, 30)


def test_t_interval_by_hand():
    x = torch.tensor([1.0, 2.0, 3.0, 4.0, 5.0])
    sem = math.sqrt(2.5) / math.sqrt(5)  # sample variance 2.5 (n - 1 = 4 in the denominator)
    out = t_interval(x)
    assert isinstance(out, Interval)
    assert out.mean == pytest.approx(3.0)
    assert out.low == pytest.approx(3.0 - 2.776445 * sem, abs=1e-5)
    assert out.high == pytest.approx(3.0 + 2.776445 * sem, abs=1e-5)
    assert out.half_width == pytest.approx(2.776445 * sem, abs=1e-5)
    assert str(out) == "3 [1.04, 4.96]"
    assert t_interval([2.0, 2.0, 2.0]) == (2.0, 2.0, 2.0)  # lists work too; no spread, no width
    assert t_interval(x, confidence=0.99).half_width > out.half_width


def test_bootstrap_is_reproducible_and_agrees_with_t_for_many_values():
    gen = torch.Generator().manual_seed(1)
    x = torch.rand(400, generator=gen) * 10
    a, b = bootstrap_ci(x, seed=3), bootstrap_ci(x, seed=3)
    assert a == b
    assert bootstrap_ci(x, seed=4) != a
    assert a.low < a.mean < a.high and a.mean == pytest.approx(x.double().mean().item())
    t = t_interval(x)
    assert a.half_width == pytest.approx(t.half_width, rel=0.1)  # both ~ 1.96 s / sqrt(n)
    assert bootstrap_ci(torch.full((5,), 0.5)) == (0.5, 0.5, 0.5)


def test_bootstrap_of_three_seeds_is_narrower_than_the_t_interval():
    seeds = [0.55, 0.62, 0.71]
    boot, t = bootstrap_ci(seeds), t_interval(seeds)
    assert boot.low >= min(seeds) and boot.high <= max(seeds)  # a resample mean cannot leave the data's range
    assert t.half_width > 2 * boot.half_width


def test_bootstrap_resamples_in_chunks_like_one_draw():
    x = torch.arange(3000, dtype=torch.float64)  # 4M // 3000 = 1333 resamples per chunk
    out = bootstrap_ci(x, n_resamples=2000, seed=0)
    assert out.low < 1499.5 < out.high


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: t_interval(torch.ones(2, 3)), "values must be one-dimensional"),
        (lambda: t_interval([1.0]), "at least 2 values"),
        (lambda: t_interval([1.0, float("nan")]), "values must be finite"),
        (lambda: t_interval([1.0, 2.0], confidence=1.0), "confidence must be a number in"),
        (lambda: bootstrap_ci([1.0, 2.0], confidence=0), "confidence must be a number in"),
        (lambda: bootstrap_ci([1.0, 2.0], n_resamples=10), "n_resamples must be an integer >= 100"),
        (lambda: bootstrap_ci([1.0, 2.0], seed=0.5), "seed must be an integer"),
        (lambda: t_critical(0.95, 0), "dof must be an integer >= 1"),
        (lambda: t_critical(0.95, 2.5), "dof must be an integer >= 1"),
    ],
)
def test_bad_input_is_named(call, name):
    with pytest.raises(ValueError, match=name):
        call()


# ---------------------------------------------------------------- per-episode metrics
def test_episode_metrics_by_hand_and_their_means_are_the_summary():
    td = hand_rollout()
    per = mingle.episode_metrics(td, dt=0.1, min_idle_s=0.3)
    assert per["success_rate"].tolist() == [1.0, 0.0]
    assert per["arrival_rate"].tolist() == [1.0, 0.0]
    assert per["collisions_agent_agent"].tolist() == [4.0, 0.0]  # two onsets for each of two robots
    assert per["collision_free_rate"].tolist() == [0.0, 1.0]
    assert per["mean_return"].tolist() == pytest.approx([6.0, 0.0])  # robot 0: 4, robot 1: 8
    assert per["idle_agents"].tolist() == [0.0, 1.0]
    ttg = per["time_to_goal_s"]
    assert ttg.shape == (2, 2) and ttg[0].tolist() == pytest.approx([0.2, 0.4]) and ttg[1].isnan().all()
    assert per["mean_time_to_goal_s"][0].item() == pytest.approx(0.3) and per["mean_time_to_goal_s"][1].isnan()
    summary = mingle.summarize(td, dt=0.1, min_idle_s=0.3)
    for key, value in per.items():
        if key not in ("time_to_goal_s", "mean_time_to_goal_s"):
            assert value.mean().item() == pytest.approx(summary[key]), key
    assert summary["mean_time_to_goal_s"] == pytest.approx(0.3)


def test_mean_time_to_goal_weighs_robots_not_episodes():
    td = hand_rollout()
    td["next", "agents", "info", "arrived"][1, 3, 0] = 1.0  # env 1: robot 0 arrives at 0.1 s, robot 1 never
    per = mingle.episode_metrics(td, dt=0.1, min_idle_s=0.3)
    assert per["mean_time_to_goal_s"].tolist() == pytest.approx([0.3, 0.1])
    summary = mingle.summarize(td, dt=0.1, min_idle_s=0.3)
    assert summary["mean_time_to_goal_s"] == pytest.approx((0.2 + 0.4 + 0.1) / 3)  # not (0.3 + 0.1) / 2


def test_evaluate_episodes_are_the_episodes_evaluate_summarises():
    env = mingle.make_env(layout="open", n_agents=2, num_envs=3, seed=0, max_steps=60)
    policy = mingle.go_to_goal(env)
    per = mingle.evaluate_episodes(policy, env, n_episodes=5, seed=7)  # two rounds: 3 + 2 episodes
    summary = mingle.evaluate(policy, env, n_episodes=5, seed=7)
    assert per["success_rate"].shape == (5,) and per["time_to_goal_s"].shape == (5, 2)
    for key in ("success_rate", "arrival_rate", "mean_return", "collision_free_rate", "blocked_agents"):
        assert per[key].mean().item() == pytest.approx(summary[key]), key
    arrived = ~per["time_to_goal_s"].isnan()
    assert per["arrival_rate"].tolist() == pytest.approx(arrived.float().mean(-1).tolist())
    with pytest.raises(ValueError, match="n_episodes must be a positive integer"):
        mingle.evaluate_episodes(policy, env, n_episodes=0)
    with pytest.raises(ValueError, match="max_steps must be None or a positive integer"):
        mingle.evaluate_episodes(policy, env, n_episodes=2, max_steps=0)


# ---------------------------------------------------------------- the gallery
def test_gallery_replays_the_measured_episodes_side_by_side(tmp_path):
    env = mingle.make_env(layout="open", n_agents=2, num_envs=4, seed=0, max_steps=25)
    policy = mingle.go_to_goal(env)
    per = mingle.evaluate_episodes(policy, env, n_episodes=4, seed=11)
    path = tmp_path / "gallery.gif"
    rollout = mingle.render_gallery(
        env, policy, env_indices=[3, 1, 0], seed=11, path=path, labels=["a", "b", "c"], columns=2, dpi=40
    )
    again = mingle.episode_metrics(rollout, dt=0.1)
    for key, value in per.items():
        assert torch.equal(value.nan_to_num(-1.0), again[key].nan_to_num(-1.0)), key
    single = mingle.Renderer(mingle.scenario_of(env), show_lidar=False, dpi=40).frame()
    with Image.open(path) as gif:
        assert gif.n_frames == 26  # the reset state, then one frame per step
        h, w, _ = single.shape
        assert gif.size == (2 * w + 6, 2 * h + 6)  # three tiles on a 2 x 2 grid, 6-pixel gaps


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"env_indices": []}, "env_indices must be a non-empty list"),
        ({"env_indices": [0, 0]}, "env_indices must be a non-empty list of distinct"),
        ({"env_indices": [2]}, "env_index must be an integer in 0..1"),
        ({"env_indices": [0, 1], "labels": ["one"]}, "labels must have one entry per env index"),
        ({"env_indices": [0, 1], "columns": 3}, "columns must be an integer in 1..2"),
        ({"steps": 0}, "steps must be a positive integer"),
        ({"dpi": 5}, "dpi must be an integer in 20..300"),
    ],
)
def test_gallery_arguments_are_checked(kwargs, message, tmp_path):
    env = mingle.make_env(layout="open", n_agents=1, num_envs=2, seed=0, max_steps=5)
    with pytest.raises(ValueError, match=message):
        mingle.render_gallery(env, None, path=tmp_path / "g.gif", **kwargs)
