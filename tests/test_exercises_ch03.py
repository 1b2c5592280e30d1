"""Chapter 3's code exercises: the references pass, typical mistakes get useful feedback."""

import math

import pytest
import torch

import mingle.exercises as ex

from helpers import make_world


def test_references_pass():
    for name in ("goal_bearing", "unicycle_step"):
        assert ex.assess(name, ex.solution(name)).passed


def world_frame_bearing(pos, heading, goal):
    """A typical mistake: the bearing in the world frame, ignoring the heading."""
    d = goal - pos
    return torch.linalg.vector_norm(d, dim=-1), torch.atan2(d[..., 1], d[..., 0])


def euler_step(pose, v, w, dt):
    """A typical mistake: one explicit Euler step instead of the exact arc."""
    x, y, th = pose.tolist()
    return torch.tensor([x + v * math.cos(th) * dt, y + v * math.sin(th) * dt, th + w * dt])


def swapped_step(pose, v, w, dt):
    """A typical mistake: sin and cos swapped."""
    x, y, th = pose.tolist()
    return torch.tensor([x + v * math.sin(th) * dt, y + v * math.cos(th) * dt, th + w * dt])


@pytest.mark.parametrize(
    "name, wrong",
    [("goal_bearing", world_frame_bearing), ("unicycle_step", euler_step), ("unicycle_step", swapped_step)],
)
def test_a_wrong_answer_names_input_expected_and_got(name, wrong):
    result = ex.assess(name, wrong)
    assert result.status == "failed"
    for part in ("failed", "input:", "expected:", "got:", "hint:"):
        assert part in result.message


def test_the_world_frame_mistake_fails_on_the_first_turned_robot():
    message = ex.assess("goal_bearing", world_frame_bearing).message
    assert "case 2 of 4 failed (goal to the right)" in message


@pytest.mark.parametrize("name", ["goal_bearing", "unicycle_step"])
def test_an_unfinished_exercise_is_not_implemented(name, capsys):
    def unfinished(*args):
        raise NotImplementedError("exercise: replace this line with your code")

    assert ex.assess(name, unfinished).status == "not implemented"
    assert ex.check(name, unfinished) is ex.solution(name)  # later cells get the reference
    out = capsys.readouterr().out
    assert "not implemented yet" in out and "reference implementation" in out


def test_a_crash_is_reported_not_raised():
    result = ex.assess("unicycle_step", lambda pose, v, w, dt: pose[3])
    assert result.status == "failed" and "IndexError" in result.message


def test_unicycle_reference_is_continuous_as_the_turn_rate_vanishes():
    pose = torch.tensor([0.1, -0.2, 0.7])
    straight = ex.solution("unicycle_step")(pose, 0.2, 0.0, 1.0)
    almost = ex.solution("unicycle_step")(pose, 0.2, 1e-6, 1.0)
    assert torch.allclose(straight, almost, atol=1e-6)


def test_goal_bearing_reference_matches_the_observation():
    env, sc = make_world(num_envs=3, seed=1)
    pos = torch.tensor([[[-1.0, 0.2]], [[0.5, 0.5]], [[1.2, -1.0]]])
    heading = torch.tensor([[0.4], [-2.5], [3.0]])
    goal = torch.tensor([[[0.3, -0.8]], [[-1.0, 1.1]], [[1.0, 1.0]]])
    sc.place(pos=pos, heading=heading, goal=goal)
    obs = sc.observation(env.agents[0])
    layout = sc.observation_layout()
    dist, bearing = ex.solution("goal_bearing")(pos[:, 0], heading[:, 0], goal[:, 0])
    cos_sin = obs[:, layout["goal_bearing_cos_sin"]]
    assert torch.allclose(obs[:, layout["goal_distance"]].squeeze(-1), dist, atol=1e-5)
    assert torch.allclose(cos_sin, torch.stack((bearing.cos(), bearing.sin()), -1), atol=1e-5)


def bearing_by_angles(pos, heading, goal):
    """Right, written otherwise: the world-frame angle minus the heading, wrapped by atan2."""
    d = goal - pos
    angle = torch.atan2(d[..., 1], d[..., 0]) - torch.as_tensor(heading, dtype=pos.dtype)
    return d.pow(2).sum(-1).sqrt(), torch.atan2(angle.sin(), angle.cos())


def arc_by_its_chord(pose, v, w, dt):
    """Right, written otherwise: the arc's chord, 2 r sin(w dt / 2) long, along the mean heading."""
    x, y, th = pose.tolist()
    chord = v * dt if w == 0 else 2 * (v / w) * math.sin(w * dt / 2)
    mean = th + w * dt / 2
    return torch.tensor([x + chord * math.cos(mean), y + chord * math.sin(mean), th + w * dt])


@pytest.mark.parametrize(("name", "right"), [("goal_bearing", bearing_by_angles), ("unicycle_step", arc_by_its_chord)])
def test_a_right_answer_written_otherwise_passes(name, right):
    result = ex.assess(name, right)
    assert result.passed, result.message


def test_no_case_asks_the_bearing_of_a_goal_at_the_robot():
    """Such a bearing is undefined: a right answer may return anything there."""
    for case in ex.EXERCISES["goal_bearing"].cases:
        pos, _, goal = case.args
        assert (goal - pos).norm(dim=-1).min() > 0.1, case.note


def test_an_unwrapped_bearing_fails_on_the_batch():
    def unwrapped(pos, heading, goal):
        d = goal - pos
        return d.norm(dim=-1), torch.atan2(d[..., 1], d[..., 0]) - torch.as_tensor(heading)

    result = ex.assess("goal_bearing", unwrapped)
    assert result.status == "failed" and "case 4 of 4" in result.message
