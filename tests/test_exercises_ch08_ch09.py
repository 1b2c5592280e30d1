"""Chapters 8 and 9: references pass, typical mistakes fail, and the references agree with the kit."""

import math

import pytest
import torch

import mingle
import mingle.exercises as ex
from mingle.world.safety import limit_speed


def test_references_pass():
    for name in ("t_interval", "wilson", "speed_cap"):
        assert ex.evaluate(name, ex.solution(name)).passed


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
        ("speed_cap", no_clamp, "case 3"),
        ("speed_cap", no_top_speed, "case 1"),
        ("speed_cap", no_margin, "case 2"),
    ],
)
def test_typical_mistakes_fail_with_the_case(name, wrong, case):
    result = ex.evaluate(name, wrong)
    assert result.status == "failed" and case in result.message and "hint:" in result.message


def test_the_exercise_interval_is_the_kits_with_its_critical_value():
    values = torch.tensor([0.62, 0.71, 0.55, 0.8, 0.49])
    low, high = ex.solution("t_interval")(values, mingle.t_critical(0.95, 4)).tolist()
    kit = mingle.t_interval(values)
    assert low == pytest.approx(kit.low, abs=1e-6) and high == pytest.approx(kit.high, abs=1e-6)


def test_wald_collapses_where_the_exercise_does_not():
    assert wald(0, 10, 1.96) == (0.0, 0.0) and wald(200, 200, 1.96) == (1.0, 1.0)
    low, high = ex.solution("wilson")(200, 200, 1.96)
    assert high == 1.0 and low < 0.99


@pytest.mark.parametrize(("successes", "n"), [(0, 10), (45, 100), (155, 200), (200, 200), (1, 3)])
def test_the_exercise_interval_is_the_kits_wilson(successes, n):
    z = 1.959963984540054  # the two-sided 95% normal quantile
    low, high = ex.solution("wilson")(successes, n, z)
    kit = mingle.wilson_interval(successes, n)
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
