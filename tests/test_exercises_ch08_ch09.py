"""Chapters 8 and 9: references pass, typical mistakes fail, and the references agree with the kit."""

import math
import statistics

import pytest
import torch

import mingle
import mingle.exercises as ex
from mingle.world.safety import limit_speed


def test_references_pass():
    for name in ("t_interval", "wilson", "symptoms", "speed_cap"):
        assert ex.assess(name, ex.solution(name)).passed


def population_sd(values, critical):
    """A typical mistake: the population standard deviation (n in the denominator)."""
    half = critical * values.std(correction=0) / math.sqrt(len(values))
    return torch.stack((values.mean() - half, values.mean() + half))


def over_n(values, critical):
    """A typical mistake: the standard error as s / n instead of s / sqrt(n)."""
    half = critical * values.std() / len(values)
    return torch.stack((values.mean() - half, values.mean() + half))


def normal_quantile(values, critical):
    """A typical mistake: 1.96 whatever the critical value handed in."""
    half = 1.96 * values.std() / math.sqrt(len(values))
    return torch.stack((values.mean() - half, values.mean() + half))


def wald(successes, n, z):
    """A typical mistake: Wald's interval p -+ z sqrt(p (1 - p) / n), a point at 0 and n successes."""
    p = successes / n
    half = z * math.sqrt(p * (1 - p) / n)
    return (max(0.0, p - half), min(1.0, p + half))


def wilson_without_the_correction_inside(successes, n, z):
    """A typical mistake: Wilson's centre with Wald's half-width (no z²/4n² term, no division)."""
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


def _flags(kl, clip, explained):
    """``symptoms``' two rules on already reduced numbers."""
    found = set()
    if kl > 0.05 or clip > 0.3:
        found.add("step too large")
    if explained < 0.2:
        found.add("critic not learning")
    return found


def first_iteration_only(history):
    """A typical mistake: judging the run by its first iteration, where every critic is untrained."""
    row = history[0]
    return _flags(row["kl_approx"], row["clip_fraction"], row["explained_variance"])


def last_iteration_only(history):
    """A typical mistake: judging the run by its last iteration alone."""
    row = history[-1]
    return _flags(row["kl_approx"], row["clip_fraction"], row["explained_variance"])


def means_not_medians(history):
    """A typical mistake: means, which one odd iteration can drag over a limit."""
    late = history[len(history) // 2 :]
    return _flags(
        statistics.mean(r["kl_approx"] for r in history),
        statistics.mean(r["clip_fraction"] for r in history),
        statistics.mean(r["explained_variance"] for r in late),
    )


def critic_over_the_whole_run(history):
    """A typical mistake: the critic judged over every iteration, including its untrained start."""
    return _flags(
        statistics.median(r["kl_approx"] for r in history),
        statistics.median(r["clip_fraction"] for r in history),
        statistics.median(r["explained_variance"] for r in history),
    )


def kl_only(history):
    """A typical mistake: the step judged by the KL alone, ignoring the clip fraction."""
    late = history[len(history) // 2 :]
    return _flags(
        statistics.median(r["kl_approx"] for r in history),
        0.0,
        statistics.median(r["explained_variance"] for r in late),
    )


def no_clamp(free, margin, gain, v_max):
    """A typical mistake: inside the margin the cap goes negative, so the robot is sent backwards."""
    return torch.minimum(gain * (free - margin), torch.full_like(free, v_max))


def no_top_speed(free, margin, gain, v_max):
    """A typical mistake: the cap ignores the robot's top speed."""
    return gain * (free - margin).clamp_min(0.0)


def no_margin(free, margin, gain, v_max):
    """A typical mistake: stopping at contact instead of at the margin."""
    return (gain * free.clamp_min(0.0)).clamp_max(v_max)


@pytest.mark.parametrize(
    ("name", "wrong", "case"),
    [
        ("t_interval", population_sd, "case 1"),
        ("t_interval", over_n, "case 1"),
        ("t_interval", normal_quantile, "case 1"),
        ("wilson", wald, "case 1"),
        ("wilson", wilson_without_the_correction_inside, "case 1"),
        ("symptoms", first_iteration_only, "case 1"),
        ("symptoms", last_iteration_only, "case 2"),
        ("symptoms", means_not_medians, "case 2"),
        ("symptoms", critic_over_the_whole_run, "case 1"),
        ("symptoms", kl_only, "case 4"),
        ("speed_cap", no_clamp, "case 3"),
        ("speed_cap", no_top_speed, "case 1"),
        ("speed_cap", no_margin, "case 2"),
    ],
)
def test_typical_mistakes_fail_with_the_case(name, wrong, case):
    result = ex.assess(name, wrong)
    assert result.status == "failed" and case in result.message and "hint:" in result.message


def test_the_exercise_interval_is_the_kits_with_its_critical_value():
    values = torch.tensor([0.62, 0.71, 0.55, 0.8, 0.49])
    low, high = ex.solution("t_interval")(values, mingle.judging.t_critical(0.95, 4)).tolist()
    kit = mingle.judging.t_interval(values)
    assert low == pytest.approx(kit.low, abs=1e-6) and high == pytest.approx(kit.high, abs=1e-6)


def test_wald_collapses_where_the_exercise_does_not():
    assert wald(0, 10, 1.96) == (0.0, 0.0) and wald(200, 200, 1.96) == (1.0, 1.0)
    low, high = ex.solution("wilson")(200, 200, 1.96)
    assert high == 1.0 and low < 0.99


@pytest.mark.parametrize(("successes", "n"), [(0, 10), (45, 100), (155, 200), (200, 200), (1, 3)])
def test_the_exercise_interval_is_the_kits_wilson(successes, n):
    z = 1.959963984540054  # the two-sided 95% normal quantile
    low, high = ex.solution("wilson")(successes, n, z)
    kit = mingle.judging.wilson_interval(successes, n)
    assert low == pytest.approx(kit.low, abs=1e-9) and high == pytest.approx(kit.high, abs=1e-9)


def test_the_exercise_cap_is_the_filters():
    free = torch.linspace(-0.1, 1.0, 50)
    v_max = 0.22
    cap = ex.solution("speed_cap")(free, 0.1, 2.0, v_max)
    filtered = limit_speed(torch.full_like(free, v_max), free, torch.full_like(free, math.inf), 0.1, 2.0)
    assert torch.allclose(cap, filtered)


def test_registering_a_layout_first_keeps_the_shipped_ones(monkeypatch):
    """Chapter 9 registers `pillars` before anything has listed the layouts."""
    from mingle.world import layouts

    monkeypatch.setattr(layouts, "_REGISTRY", {})  # as in a fresh interpreter
    region = [[-0.5, -0.5], [0.5, 0.5]]
    mingle.register_layout({"name": "lonely", "size": [2.0, 2.0], "routes": [{"spawn": region, "goal": region}]})
    names = mingle.list_layouts()
    assert "lonely" in names and {"open", "doors", "clutter"} <= set(names)


def test_symptoms_reads_a_real_history(tmp_path):
    """The exercise's reference reads the rows ``mingle.judging.read_run`` returns from a tiny run."""
    cfg = mingle.config(
        [
            "env.layout=open",
            "env.n_agents=1",
            "env.num_envs=4",
            "env.max_steps=20",
            "train.frames=240",
            "train.frames_per_batch=80",
            "train.minibatch_size=40",
            "train.epochs=1",
            "log.progress=false",
            "log.gif=false",
            "log.tensorboard=false",
            f"log.dir={tmp_path}",
            "log.name=tiny",
        ]
    )
    history = mingle.judging.read_run(mingle.train(cfg).run_dir).history
    assert ex.solution("symptoms")(history) <= {"step too large", "critic not learning"}


def test_the_colleagues_run_changes_one_knob():
    common = ["env.layout=corridor", "seed=0"]
    recipe = ex.ch08.colleague_recipe(common)
    assert recipe[: len(common)] == common and len(recipe) == len(common) + 1
    assert mingle.config(recipe).train.lr < mingle.config(common).train.lr / 100


def t_interval_by_hand(values, critical):
    """Right, written otherwise: the sample variance from its sum of squares, a tuple of two tensors."""
    n = len(values)
    mean = values.sum() / n
    s = (((values - mean) ** 2).sum() / (n - 1)).sqrt()
    return (mean - critical * s / n**0.5, mean + critical * s / n**0.5)


def wilson_by_the_quadratic(successes, n, z):
    """Right, written otherwise: the roots of (p - q)^2 = z^2 q (1 - q) / n, as a tensor."""
    p = successes / n
    a, b, c = 1 + z * z / n, -(2 * p + z * z / n), p * p
    root = math.sqrt(b * b - 4 * a * c)
    return torch.tensor([(-b - root) / (2 * a), (-b + root) / (2 * a)], dtype=torch.float64)


def symptoms_with_sorted_middles(history):
    """Right, written otherwise: medians by sorting, the flags collected in a list turned set."""

    def median(xs):
        xs = sorted(xs)
        mid = len(xs) // 2
        return xs[mid] if len(xs) % 2 else (xs[mid - 1] + xs[mid]) / 2

    flags = []
    if median([r["kl_approx"] for r in history]) > 0.05 or median([r["clip_fraction"] for r in history]) > 0.3:
        flags.append("step too large")
    if median([r["explained_variance"] for r in history[len(history) // 2 :]]) < 0.2:
        flags.append("critic not learning")
    return set(flags)


def speed_cap_by_clamp(free, margin, gain, v_max):
    """Right, written otherwise: one clamp between 0 and the top speed."""
    return torch.clamp(gain * (free - margin), min=0.0, max=v_max)


@pytest.mark.parametrize(
    ("name", "right"),
    [
        ("t_interval", t_interval_by_hand),
        ("wilson", wilson_by_the_quadratic),
        ("symptoms", symptoms_with_sorted_middles),
        ("speed_cap", speed_cap_by_clamp),
    ],
)
def test_a_right_answer_written_otherwise_passes(name, right):
    result = ex.assess(name, right)
    assert result.passed, result.message


def test_symptoms_as_a_list_fails_and_names_the_type():
    message = ex.assess("symptoms", lambda history: sorted(ex.solution("symptoms")(history))).message
    assert "case 1 of" in message and "a list where a set is expected" in message, message
