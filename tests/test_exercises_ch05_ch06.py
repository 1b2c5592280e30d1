"""Chapters 5 and 6: references pass, typical mistakes fail, and the references agree with the kit."""

import pytest
import torch

import mingle.exercises as ex
from mingle.curriculum import rolling_success_rule
from mingle.world.metrics import stall_clock

from helpers import drive, make_world


def test_references_pass():
    for name in ("stall_clock", "deadlock", "steady_promotion"):
        assert ex.evaluate(name, ex.solution(name)).passed


def clock_ignoring_goal(previous, progress, on_goal, dt, min_progress):
    return torch.where(progress < min_progress, previous + dt, torch.zeros_like(previous))


def deadlock_strict(stalled_s, on_goal, window_s):
    return -(~on_goal & (stalled_s > window_s)).float()


def deadlock_bool(stalled_s, on_goal, window_s):
    return ~on_goal & (stalled_s >= window_s)


@pytest.mark.parametrize(
    ("name", "wrong", "case"),
    [
        ("stall_clock", clock_ignoring_goal, "case 2"),
        ("deadlock", deadlock_strict, "case 2"),
        ("deadlock", deadlock_bool, "case 1"),
        ("steady_promotion", rolling_success_rule, "case 3"),  # the mean rule is fooled by one lucky run
    ],
)
def test_typical_mistakes_fail_with_the_case(name, wrong, case):
    result = ex.evaluate(name, wrong)
    assert result.status == "failed" and case in result.message


def test_the_exercise_clock_is_the_worlds():
    prev, progress = torch.rand(4, 3), torch.randn(4, 3) * 0.01
    on_goal = torch.rand(4, 3) > 0.7
    expected = stall_clock(prev, progress, on_goal, 0.1, 0.002)
    assert torch.equal(ex.solution("stall_clock")(prev, progress, on_goal, 0.1, 0.002), expected)


def test_the_exercise_term_plugs_into_the_world_and_matches_the_built_in():
    mine = ex.solution("deadlock")
    env, sc = make_world(
        layout="open",
        n_agents=1,
        deadlock_s=0.45,
        reward={"deadlock": 1.0},
        reward_terms={"mine": lambda v: mine(v.stalled_s, v.on_goal, v.deadlock_s)},
    )
    sc.place(pos=[[0.0, 0.0]], heading=[0.0], goal=[[1.0, 0.0]])
    for _ in range(6):
        _, _, _, infos = drive(env, 0.0, 0.0, 1)
        assert infos[0]["reward_mine"].item() == infos[0]["reward_deadlock"].item()
    assert infos[0]["reward_mine"].item() == -1.0
