"""Chapter 5: the state-size exercise passes as written, typical mistakes fail, and it agrees
with the width of the real world's global state."""

import pytest
import torch

import mingle
import mingle.exercises as ex


def test_reference_passes():
    assert ex.assess("state_size", ex.solution("state_size")).passed


def forgets_the_time(n_robots, n_doors, n_barriers, n_obstacles, time_left=True):
    return 8 * n_robots + n_doors + n_barriers + 2 * n_obstacles


def always_the_time(n_robots, n_doors, n_barriers, n_obstacles, time_left=True):
    return 8 * n_robots + n_doors + n_barriers + 2 * n_obstacles + 1


def one_per_obstacle(n_robots, n_doors, n_barriers, n_obstacles, time_left=True):
    return 8 * n_robots + n_doors + n_barriers + n_obstacles + int(time_left)


@pytest.mark.parametrize(
    ("wrong", "case"),
    [(forgets_the_time, "case 1"), (always_the_time, "case 4"), (one_per_obstacle, "case 3")],
)
def test_typical_mistakes_fail_with_the_case(wrong, case):
    result = ex.assess("state_size", wrong)
    assert result.status == "failed" and case in result.message and "hint:" in result.message


@pytest.mark.parametrize(
    ("options", "counts"),
    [
        ({"layout": "intersection", "n_agents": 3}, (3, 0, 0, 0)),
        ({"layout": "doors_clutter", "n_agents": 6, "n_obstacles": 2}, (6, 2, 0, 2)),
        ({"layout": "doors", "n_agents": 2, "time_in_state": False}, (2, 2, 0, 0)),
    ],
)
def test_the_exercise_counts_the_real_state(options, counts):
    env = mingle.make_env(num_envs=1, seed=0, **options)
    width = env.observation_spec["state"].shape[-1]
    time_left = options.get("time_in_state", True)
    assert ex.solution("state_size")(*counts, time_left) == width
    assert forgets_the_time(*counts, time_left) != width or not time_left


def gae_with_not_done(rewards, values, next_values, done, gamma, lmbda):
    """Right, written otherwise: the mask from ``~done`` and a list built backwards."""
    keep = (~done).float()
    out, running = [], 0.0
    for t in range(len(rewards) - 1, -1, -1):
        delta = rewards[t] + gamma * keep[t] * next_values[t] - values[t]
        running = delta + gamma * lmbda * keep[t] * running
        out.insert(0, running)
    return torch.stack(out)


def gae_ignoring_done(rewards, values, next_values, done, gamma, lmbda):
    delta = rewards + gamma * next_values - values
    adv, running = torch.zeros_like(rewards), 0.0
    for t in reversed(range(len(rewards))):
        running = delta[t] + gamma * lmbda * running
        adv[t] = running
    return adv


def gae_one_minus_done(rewards, values, next_values, done, gamma, lmbda):
    """Right for 0/1 integers only: ``1 - done`` is refused by torch on a boolean tensor."""
    return ex.solution("gae")(rewards, values, next_values, torch.as_tensor(1 - done), gamma, lmbda)


def test_gae_accepts_a_right_answer_written_otherwise():
    assert ex.assess("gae", ex.solution("gae")).passed
    assert ex.assess("gae", gae_with_not_done).passed


def test_gae_cases_use_boolean_done_as_the_chapter_says():
    assert all(case.args[3].dtype == torch.bool for case in ex.EXERCISES["gae"].cases)
    result = ex.assess("gae", gae_one_minus_done)
    assert result.status == "failed" and "raised" in result.message


def test_gae_that_looks_past_an_episode_end_fails():
    result = ex.assess("gae", gae_ignoring_done)
    assert result.status == "failed" and "case 3" in result.message and "hint:" in result.message


def test_feedback_prints_inputs_rounded():
    result = ex.assess("gae", gae_ignoring_done)
    assert "0.30000001192092896" not in result.message and "0.9" in result.message
