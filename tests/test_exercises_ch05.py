"""Chapter 5: the state-size exercise passes as written, typical mistakes fail, and it agrees
with the width of the real world's global state."""

import pytest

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


def state_size_from_a_table(n_robots, n_doors, n_barriers, n_obstacles, time_left=True):
    """Right, written otherwise: each entity's size from a table, summed."""
    per = {"robot": (8, n_robots), "door": (1, n_doors), "barrier": (1, n_barriers), "obstacle": (2, n_obstacles)}
    return sum(size * count for size, count in per.values()) + (1 if time_left else 0)


def test_a_right_answer_written_otherwise_passes():
    result = ex.assess("state_size", state_size_from_a_table)
    assert result.passed, result.message


def test_chapter_5_leaves_gae_to_chapter_4():
    """GAE is taught once, in chapter 4 (at a truncation); chapter 5 registers no second one."""
    assert "gae" not in ex.EXERCISES and "gae_with_truncation" in ex.EXERCISES
    assert [n for n, m in ex.CHAPTER_OF.items() if m == "mingle.exercises.ch05"] == ["state_size"]


def test_feedback_names_the_failing_case_and_its_input():
    message = ex.assess("state_size", one_per_obstacle).message
    assert "case 3 of 5 failed (doors_clutter" in message and "input:    6, 2, 0, 2" in message, message
