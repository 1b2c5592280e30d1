"""Chapters 10 and 11: references pass, typical mistakes fail, and the references agree with the world."""

import math

import pytest
import torch

import mingle.exercises as ex

from helpers import drive, make_world


def test_references_pass():
    for name in ("facing_goal", "scan_to_rays"):
        assert ex.assess(name, ex.solution(name)).passed


def facing_world_frame(pos, heading, goal, on_goal):
    """A typical mistake: the goal's world-frame direction, ignoring the heading."""
    d = goal - pos
    return torch.where(on_goal, torch.zeros_like(heading), torch.cos(torch.atan2(d[..., 1], d[..., 0])))


def facing_without_goal_check(pos, heading, goal, on_goal):
    """A typical mistake: robots on their goal still scored."""
    d = goal - pos
    return torch.cos(torch.atan2(d[..., 1], d[..., 0]) - heading)


def facing_keepdim(pos, heading, goal, on_goal):
    """A typical mistake: a trailing dimension, [B, N, 1] instead of [B, N]."""
    return ex.solution("facing_goal")(pos, heading, goal, on_goal)[..., None]


def first_beams(ranges, angle_min, angle_increment, n_rays=24, range_min=0.12, range_max=3.5):
    """A typical mistake: the first n_rays beams instead of evenly spaced ones."""
    return torch.as_tensor(ranges)[:n_rays].nan_to_num(range_max).clamp(range_min, range_max)


def ignores_angle_min(ranges, angle_min, angle_increment, n_rays=24, range_min=0.12, range_max=3.5):
    """A typical mistake: assuming every scan starts straight ahead."""
    return ex.solution("scan_to_rays")(ranges, 0.0, angle_increment, n_rays, range_min, range_max)


def clamp_only(ranges, angle_min, angle_increment, n_rays=24, range_min=0.12, range_max=3.5):
    """A typical mistake: clipping without reading 'no return' as the maximum range."""
    index = torch.round((torch.arange(n_rays) * 2 * math.pi / n_rays - angle_min) / angle_increment).long()
    return torch.as_tensor(ranges)[index % len(ranges)].clamp(range_min, range_max)


@pytest.mark.parametrize(
    ("name", "wrong", "case"),
    [
        ("facing_goal", facing_world_frame, "case 2"),
        ("facing_goal", facing_without_goal_check, "case 3"),
        ("facing_goal", facing_keepdim, "case 1"),
        ("scan_to_rays", first_beams, "case 1"),
        ("scan_to_rays", clamp_only, "case 2"),
        ("scan_to_rays", ignores_angle_min, "case 3"),
    ],
)
def test_typical_mistakes_fail_with_the_case(name, wrong, case):
    result = ex.assess(name, wrong)
    assert result.status == "failed" and case in result.message
    assert "hint:" in result.message


@pytest.mark.parametrize("name", ["facing_goal", "scan_to_rays"])
def test_an_unfinished_exercise_falls_back_to_the_reference(name, capsys):
    def unfinished(*args):
        raise NotImplementedError

    assert ex.check(name, unfinished) is ex.solution(name)
    assert "not implemented yet" in capsys.readouterr().out


def test_facing_goal_is_the_cosine_the_robot_observes_and_plugs_into_the_world():
    facing = ex.solution("facing_goal")
    env, sc = make_world(
        layout="open",
        n_agents=2,
        num_envs=3,
        seed=2,
        reward_terms={"facing": lambda v: facing(v.pos, v.heading, v.goal, v.on_goal)},
        reward={"facing": 0.5},
    )
    _, _, _, infos = drive(env, 0.1, 0.5, 3)
    v = sc.view
    cos_sin = sc.observation_layout()["goal_bearing_cos_sin"]
    cos = torch.stack([sc.observation(a)[:, cos_sin][:, 0] for a in env.agents], 1)
    expected = torch.where(v.on_goal, torch.zeros_like(cos), cos)
    assert torch.allclose(facing(v.pos, v.heading, v.goal, v.on_goal), expected, atol=1e-5)
    got = torch.stack([info["reward_facing"] for info in infos], 1).reshape(3, 2)
    assert torch.allclose(got, 0.5 * expected, atol=1e-5)


def test_a_360_beam_scan_reduces_to_the_24_beams_the_policy_reads():
    pose = {"pos": [[-0.7, 0.3]], "heading": [0.4]}
    readings = {}
    for n in (360, 24):
        env, sc = make_world(layout="corridor", n_agents=1, n_rays=n)
        sc.place(**pose)
        readings[n] = sc.view.lidar[0, 0]
    rays = ex.solution("scan_to_rays")(readings[360], 0.0, 2 * math.pi / 360)
    assert rays.shape == (24,)
    assert torch.allclose(rays, readings[24], atol=1e-4)


def facing_by_dot_product(pos, heading, goal, on_goal):
    """Right, written otherwise: the unit heading dotted with the unit direction to the goal."""
    d = goal - pos
    unit = d / d.norm(dim=-1, keepdim=True).clamp_min(1e-9)
    cos = unit[..., 0] * heading.cos() + unit[..., 1] * heading.sin()
    return cos.masked_fill(on_goal, 0.0)


def rays_beam_by_beam(ranges, angle_min, angle_increment, n_rays=24, range_min=0.12, range_max=3.5):
    """Right, written otherwise: one kit beam at a time, in plain Python numbers."""
    m, out = len(ranges), []
    for k in range(n_rays):
        r = float(ranges[round((2 * math.pi * k / n_rays - angle_min) / angle_increment) % m])
        if math.isnan(r) or r == 0.0 or r == math.inf:
            r = range_max
        out.append(min(max(r, range_min), range_max))
    return torch.tensor(out)


@pytest.mark.parametrize(
    ("name", "right"), [("facing_goal", facing_by_dot_product), ("scan_to_rays", rays_beam_by_beam)]
)
def test_a_right_answer_written_otherwise_passes(name, right):
    result = ex.assess(name, right)
    assert result.passed, result.message
