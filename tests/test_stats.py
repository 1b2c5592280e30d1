"""Confidence intervals, per-episode metrics and the gallery that replays measured episodes."""

import doctest
import math

import pytest
import torch
from PIL import Image

import mingle
from mingle.judging import stats
from mingle.judging.stats import (
    Interval,
    bootstrap_ci,
    detectable_difference,
    power,
    seeds_per_arm,
    t_critical,
    t_interval,
    welch_interval,
    wilson_interval,
)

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


# ---------------------------------------------------------------- Wilson's interval for a rate
Z95 = 1.959963984540054  # the normal's two-sided 95% critical value


def wilson_by_hand(k: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The roots q of (p - q)^2 = z^2 q (1 - q) / n: the quadratic (1 + z²/n) q² - (2p + z²/n) q + p² = 0."""
    p = k / n
    a, b, c = 1 + z * z / n, -(2 * p + z * z / n), p * p
    root = math.sqrt(b * b - 4 * a * c)
    return (-b - root) / (2 * a), (-b + root) / (2 * a)


def test_wilson_interval_by_hand():
    for k, n in [(0, 10), (10, 10), (45, 100), (1, 3), (199, 200)]:
        out = wilson_interval(k, n)
        assert isinstance(out, Interval) and out.mean == k / n
        assert (out.low, out.high) == pytest.approx(wilson_by_hand(k, n), abs=1e-12)
    assert wilson_interval(0, 10) == pytest.approx((0.0, 0.0, 0.27753), abs=1e-5)  # z²/(n + z²) = 3.8415 / 13.8415
    assert wilson_interval(10, 10) == pytest.approx((1.0, 0.72247, 1.0), abs=1e-5)
    assert wilson_interval(45, 100) == pytest.approx((0.45, 0.35614, 0.54755), abs=1e-5)
    assert wilson_interval(0, 10).low == 0.0 and wilson_interval(10, 10).high == 1.0  # exact ends, no rounding
    z99 = 2.5758293035489  # 99%: wider
    assert (wilson_interval(3, 20, 0.99).low, wilson_interval(3, 20, 0.99).high) == pytest.approx(
        wilson_by_hand(3, 20, z99), abs=1e-12
    )


def test_wilson_interval_properties():
    for n in (1, 2, 7, 50, 333):
        for k in range(0, n + 1, max(1, n // 7)):
            out = wilson_interval(k, n)
            assert 0.0 <= out.low <= out.mean <= out.high <= 1.0
            assert out.high - out.low > 0  # it never collapses, not even at 0 or n successes
            mirror = wilson_interval(n - k, n)
            assert (mirror.low, mirror.high) == pytest.approx((1 - out.high, 1 - out.low), abs=1e-12)
    widths = [wilson_interval(n // 2, n).half_width for n in (10, 100, 1000, 10000)]
    assert widths == sorted(widths, reverse=True) and widths[-1] < 0.01  # shrinks with n, as 1 / sqrt(n)
    assert widths[1] / widths[2] == pytest.approx(math.sqrt(10), rel=0.02)
    assert wilson_interval(0, 100).high < wilson_interval(0, 10).high
    assert wilson_interval(5, 10, 0.99).half_width > wilson_interval(5, 10, 0.9).half_width


# ---------------------------------------------------------------- Welch's interval for a difference
def test_welch_interval_by_hand():
    out = welch_interval([0.8, 0.9, 1.0], [0.5, 0.6, 0.7])  # s² = 0.01 each: dof = 4 exactly
    se = math.sqrt(0.01 / 3 + 0.01 / 3)
    assert out == pytest.approx((0.3, 0.3 - 2.776445 * se, 0.3 + 2.776445 * se), abs=1e-6)
    # unequal spread: u = (5/3)/4, v = 0.005/2, dof = (u + v)² / (u²/3 + v²/1) = 3.04, rounded down to 3
    a, b = [1.0, 2.0, 3.0, 4.0], [10.0, 10.1]
    u, v = (5 / 3) / 4, 0.005 / 2
    assert (u + v) ** 2 / (u * u / 3 + v * v) == pytest.approx(3.036, abs=1e-3)
    out = welch_interval(a, b)
    h = 3.182446 * math.sqrt(u + v)  # t*(0.95, 3)
    assert out == pytest.approx((-7.55, -7.55 - h, -7.55 + h), abs=1e-5)
    assert welch_interval(b, a) == pytest.approx((7.55, 7.55 - h, 7.55 + h), abs=1e-5)
    assert welch_interval([1.0, 1.0], [0.5, 0.5]) == (0.5, 0.5, 0.5)  # no spread, no width
    # equal sizes and spreads: the same as Student's pooled interval (dof 2n - 2)
    x, y = [0.1, 0.3, 0.2, 0.4], [0.2, 0.4, 0.3, 0.5]
    pooled = t_critical(0.95, 6) * math.sqrt(torch.tensor(x).var().item() * 2 / 4)
    assert welch_interval(x, y).half_width == pytest.approx(pooled, rel=1e-6)


# ---------------------------------------------------------------- power and the detectable difference
# Student's two-sample t test, sigma 0.08, difference 0.10 (effect size 1.25): the power from the
# noncentral t distribution (numerical integration over the chi-square density of the pooled variance)
NONCENTRAL_T = {10: 0.7529, 11: 0.7963, 12: 0.8329, 5: 0.4130}


def test_power_matches_the_noncentral_t_distribution():
    for n, expected in NONCENTRAL_T.items():
        assert power(0.10, 0.08, n, test="student") == pytest.approx(expected, abs=0.003), n
    assert power(0.0, 0.08, 5, test="student") == pytest.approx(0.05, abs=0.003)  # no difference: the test's level
    assert power(0.0, 0.08, 5, alpha=0.1, test="student") == pytest.approx(0.10, abs=0.004)
    assert 0.03 < power(0.0, 0.08, 5) < 0.05  # Welch's, with its dof rounded down, is conservative
    assert power(-0.10, 0.08, 7) == power(0.10, 0.08, 7)  # two-sided
    assert power(0.10, 0.08, 7) == power(1.0, 0.8, 7)  # only difference / sigma matters
    grid = [power(d, 0.08, 5) for d in (0.0, 0.05, 0.1, 0.2, 0.4)]
    assert grid == sorted(grid) and grid[-1] > 0.999
    assert power(0.10, 0.08, 5, seed=1) == pytest.approx(power(0.10, 0.08, 5, seed=2), abs=0.01)


def test_welch_power_agrees_with_running_the_test_on_simulated_seeds():
    gen = torch.Generator().manual_seed(0)
    reps, n, sigma, diff = 20_000, 5, 0.08, 0.10
    a = torch.randn(reps, n, generator=gen, dtype=torch.float64) * sigma
    b = torch.randn(reps, n, generator=gen, dtype=torch.float64) * sigma + diff
    u, v = a.var(1) / n, b.var(1) / n
    dof = ((u + v) ** 2 / ((u * u + v * v) / (n - 1))).floor().clamp(min=n - 1).long()
    crit = torch.tensor([t_critical(0.95, int(k)) for k in range(n - 1, 2 * n - 1)], dtype=torch.float64)
    rejected = (b.mean(1) - a.mean(1)).abs() > crit[dof - (n - 1)] * (u + v).sqrt()
    rate = rejected.double().mean().item()  # binomial sd ~0.0034
    assert power(diff, sigma, n) == pytest.approx(rate, abs=0.012)


def test_detectable_difference_and_seeds_per_arm():
    d5 = detectable_difference(0.08, 5)
    assert power(d5, 0.08, 5) == pytest.approx(0.8, abs=1e-6)  # it solves power(d) = 0.8 on the same draws
    assert detectable_difference(0.16, 5) == pytest.approx(2 * d5, rel=1e-8)  # in units of sigma
    assert detectable_difference(0.08, 5, power=0.9) > d5 > detectable_difference(0.08, 5, power=0.5)
    assert detectable_difference(0.08, 3) > d5 > detectable_difference(0.08, 10) > detectable_difference(0.08, 30)
    assert detectable_difference(0.08, 5, alpha=0.01) > d5
    # the textbook case: 11 seeds per arm detect 0.10 with just under 80% power, 12 with just over
    assert detectable_difference(0.08, 11, test="student") == pytest.approx(0.1, abs=0.002)
    assert detectable_difference(0.08, 11, test="student") > 0.1 > detectable_difference(0.08, 12, test="student")
    assert seeds_per_arm(0.10, 0.08, test="student") == 12
    assert seeds_per_arm(-0.10, 0.08, test="student") == 12
    # many seeds: the normal approximation (z_0.975 + z_0.8) sigma sqrt(2 / n)
    assert detectable_difference(0.08, 400, test="student") == pytest.approx(
        2.8016 * 0.08 * math.sqrt(2 / 400), rel=0.005
    )
    for difference in (0.3, 0.05):  # the fewest: enough power with n seeds, not with n - 1
        n = seeds_per_arm(difference, 0.08)
        assert power(difference, 0.08, n) >= 0.8 > power(difference, 0.08, n - 1)


@pytest.mark.parametrize(
    ("call", "message"),
    [
        (lambda: wilson_interval(0, 0), "n must be an integer >= 1"),
        (lambda: wilson_interval(11, 10), r"successes must be an integer >= 0 and <= n = 10, got 11"),
        (lambda: wilson_interval(-1, 10), "successes must be an integer >= 0"),
        (lambda: wilson_interval(2.5, 10), "successes must be an integer"),
        (lambda: wilson_interval(1, 10, confidence=1.5), r"confidence must be a number in \(0, 1\)"),
        (lambda: welch_interval([1.0], [1.0, 2.0]), "a needs at least 2 values"),
        (lambda: welch_interval([1.0, 2.0], [float("nan"), 1.0]), "b must be finite"),
        (lambda: power(0.1, 0.0, 5), "sigma must be a finite number > 0"),
        (lambda: power(0.1, 0.08, 1), "n_per_arm must be an integer >= 2"),
        (lambda: power(0.1, 0.08, 5, alpha=0), r"alpha must be a number in \(0, 1\)"),
        (lambda: power(math.inf, 0.08, 5), "difference must be a finite number"),
        (lambda: power(0.1, 0.08, 5, test="z"), "test must be one of"),
        (lambda: power(0.1, 0.08, 5, simulations=10), "simulations must be an integer >= 1000"),
        (lambda: detectable_difference(0.08, 5, power=0.01), r"power must be a number in \(alpha, 1\)"),
        (lambda: detectable_difference(0.08, 5, power=1.0), r"power must be a number in \(alpha, 1\)"),
        (lambda: detectable_difference(0.08, 5, seed=0.5), "seed must be an integer"),
        (lambda: seeds_per_arm(0.0, 0.08), "difference must be a finite number other than 0"),
        (lambda: seeds_per_arm(0.001, 0.08, max_n=50), "needs more than max_n = 50 seeds"),
    ],
)
def test_bad_rates_and_power_arguments_are_named(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_docstring_examples_run():
    result = doctest.testmod(stats, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 8 and result.failed == 0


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
