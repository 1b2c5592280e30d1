"""Chapter 2's exercises: the checks accept the reference, explain wrong answers, and the student
copy of the chapter keeps no solution."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch

from mingle import exercises
from mingle.students import student_notebook

CHAPTER = Path(__file__).resolve().parents[1] / "notebooks" / "02_torchrl_tensordict.ipynb"


def not_implemented(*args):
    raise NotImplementedError("exercise: replace this line with your code")


def undiscounted(rewards, gamma):
    return float(rewards.sum(0).mean())


def summed_over_agents(rewards, gamma):
    discount = gamma ** torch.arange(rewards.shape[0], dtype=rewards.dtype)
    return float((discount[:, None] * rewards).sum())


def ignores_done(rewards, done, gamma):
    out, future = torch.zeros_like(rewards), torch.zeros_like(rewards[0])
    for t in reversed(range(rewards.shape[0])):
        future = rewards[t] + gamma * future
        out[t] = future
    return out


def bool_arithmetic(rewards, done, gamma):
    out, future = torch.zeros_like(rewards), torch.zeros_like(rewards[0])
    for t in reversed(range(rewards.shape[0])):
        future = rewards[t] + gamma * future * (1 - done[t])  # an error for boolean tensors
        out[t] = future
    return out


def time_limit_as_terminated(dist, prev_dist, step_count, max_steps, goal_radius):
    reward = (prev_dist - dist).unsqueeze(-1)
    terminated = (dist < goal_radius).all(-1, keepdim=True) | (step_count >= max_steps).unsqueeze(-1)
    truncated = torch.zeros_like(terminated)  # the time limit reported as the end of the task
    return reward, terminated, truncated, terminated | truncated


def agent_dim_last(dist, prev_dist, step_count, max_steps, goal_radius):
    reward = (prev_dist - dist).unsqueeze(1)  # [E, 1, N]: the agent dimension in the wrong place
    terminated = (dist < goal_radius).all(-1, keepdim=True)
    truncated = (step_count >= max_steps).unsqueeze(-1)
    return reward, terminated, truncated, terminated | truncated


def flags_without_trailing_dim(dist, prev_dist, step_count, max_steps, goal_radius):
    terminated = (dist < goal_radius).all(-1)  # [E] instead of [E, 1]
    truncated = step_count >= max_steps
    return (prev_dist - dist).unsqueeze(-1), terminated, truncated, terminated | truncated


def any_robot_ends_it(dist, prev_dist, step_count, max_steps, goal_radius):
    terminated = (dist < goal_radius).any(-1, keepdim=True)  # one robot home ends the team's episode
    truncated = (step_count >= max_steps).unsqueeze(-1)
    return (prev_dist - dist).unsqueeze(-1), terminated, truncated, terminated | truncated


def truncated_only_if_not_terminated(dist, prev_dist, step_count, max_steps, goal_radius):
    terminated = (dist < goal_radius).all(-1, keepdim=True)
    truncated = (step_count >= max_steps).unsqueeze(-1) & ~terminated
    return (prev_dist - dist).unsqueeze(-1), terminated, truncated, terminated | truncated


def reward_sign_flipped(dist, prev_dist, step_count, max_steps, goal_radius):
    terminated = (dist < goal_radius).all(-1, keepdim=True)
    truncated = (step_count >= max_steps).unsqueeze(-1)
    return (dist - prev_dist).unsqueeze(-1), terminated, truncated, terminated | truncated


def done_forgets_truncated(dist, prev_dist, step_count, max_steps, goal_radius):
    terminated = (dist < goal_radius).all(-1, keepdim=True)
    truncated = (step_count >= max_steps).unsqueeze(-1)
    return (prev_dist - dist).unsqueeze(-1), terminated, truncated, terminated.clone()


@pytest.mark.parametrize("name", ["team_return", "returns_to_go", "step_outcome"])
def test_reference_passes(name):
    result = exercises.assess(name, exercises.solution(name))
    assert result.status == "passed", result.message
    assert "cases passed" in result.message


@pytest.mark.parametrize(
    ("name", "wrong"),
    [
        ("team_return", undiscounted),
        ("team_return", summed_over_agents),
        ("returns_to_go", ignores_done),
        ("step_outcome", time_limit_as_terminated),
        ("step_outcome", agent_dim_last),
        ("step_outcome", flags_without_trailing_dim),
        ("step_outcome", any_robot_ends_it),
        ("step_outcome", truncated_only_if_not_terminated),
        ("step_outcome", reward_sign_flipped),
        ("step_outcome", done_forgets_truncated),
    ],
)
def test_wrong_answer_is_explained(name, wrong):
    result = exercises.assess(name, wrong)
    assert result.status == "failed"
    for part in ("input:", "expected:", "got:", "hint:"):
        assert part in result.message, result.message


def test_undiscounted_return_fails_on_the_discounted_case():
    result = exercises.assess("team_return", undiscounted)
    assert "case 2 of 3" in result.message and "gamma = 0.9" in result.message


@pytest.mark.parametrize(
    ("wrong", "case"),
    [
        (time_limit_as_terminated, "case 2 of 4"),
        (agent_dim_last, "case 1 of 4"),
        (flags_without_trailing_dim, "case 1 of 4"),
        (any_robot_ends_it, "case 3 of 4"),
        (truncated_only_if_not_terminated, "case 4 of 4"),
        (done_forgets_truncated, "case 2 of 4"),
    ],
)
def test_step_outcome_names_the_case_that_gives_the_mistake_away(wrong, case):
    result = exercises.assess("step_outcome", wrong)
    assert case in result.message, result.message


def test_step_outcome_shapes_and_flags():
    dist = torch.tensor([[0.05, 0.02, 0.09], [0.5, 0.02, 0.09]])
    reward, terminated, truncated, done = exercises.solution("step_outcome")(
        dist, dist + 0.1, torch.tensor([5, 2]), 5, 0.1
    )
    assert reward.shape == (2, 3, 1) and torch.allclose(reward, torch.full((2, 3, 1), 0.1))
    for flag in (terminated, truncated, done):
        assert flag.shape == (2, 1) and flag.dtype == torch.bool
    assert terminated.flatten().tolist() == [True, False]
    assert truncated.flatten().tolist() == [True, False]  # the time limit, even on the finishing step
    assert done.flatten().tolist() == [True, False]


def test_an_exception_is_reported_not_raised():
    result = exercises.assess("returns_to_go", bool_arithmetic)
    assert result.status == "failed"
    assert "raised" in result.message


@pytest.mark.parametrize("name", ["team_return", "returns_to_go", "step_outcome"])
def test_not_implemented_falls_back_to_the_reference(name, capsys):
    assert exercises.assess(name, not_implemented).status == "not implemented"
    fn = exercises.check(name, not_implemented)
    assert fn is exercises.solution(name)
    assert "not implemented yet" in capsys.readouterr().out


def test_a_passing_function_is_returned_as_is():
    def mine(rewards, gamma):
        return float(sum(gamma**t * rewards[t] for t in range(rewards.shape[0])).mean())

    assert exercises.check("team_return", mine) is mine


def test_team_return_matches_reward_sum_at_gamma_one():
    rewards = torch.tensor([[0.5, -1.0, 0.0], [0.25, 0.0, 1.0]])
    assert exercises.solution("team_return")(rewards, 1.0) == pytest.approx(float(rewards.sum(0).mean()))


def test_returns_to_go_restarts_after_done():
    rewards = torch.ones(4, 2)
    done = torch.tensor([False, True, False, True])
    got = exercises.solution("returns_to_go")(rewards, done, 0.5)
    assert torch.allclose(got, torch.tensor([[1.5, 1.5], [1.0, 1.0], [1.5, 1.5], [1.0, 1.0]]))


def test_student_copy_of_chapter_keeps_no_solution():
    nb = student_notebook(json.loads(CHAPTER.read_text()))
    sources = ["".join(c["source"]) if isinstance(c["source"], list) else c["source"] for c in nb["cells"]]
    assert not any("{solution}" in s for s in sources)
    assert not any("BEGIN SOLUTION" in s or "END SOLUTION" in s for s in sources)
    for name in ("team_return", "returns_to_go", "step_outcome"):
        (cell,) = [s for s in sources if s.startswith(f"def {name}(")]
        assert "raise NotImplementedError" in cell
        assert any(f'mingle.exercises.check("{name}", {name})' in s for s in sources)
    assert sum(s.count("**Exercise 2.") for s in sources) == 5, "the exercises, as the reader notebook shows them"


def team_return_as_a_tensor(rewards, gamma):
    """Right, written otherwise: the agents' mean first, and the 0-d tensor left as it is."""
    per_step = rewards.mean(1)
    return sum(gamma**t * per_step[t] for t in range(per_step.shape[0]))


def returns_to_go_with_where(rewards, done, gamma):
    """Right, written otherwise: the future cut with torch.where, the rows stacked at the end."""
    rows, future = [], torch.zeros(rewards.shape[1])
    for t in range(rewards.shape[0] - 1, -1, -1):
        future = rewards[t] + gamma * torch.where(done[t], torch.zeros_like(future), future)
        rows.append(future)
    return torch.stack(rows[::-1])


def step_outcome_otherwise(dist, prev_dist, step_count, max_steps, goal_radius):
    """Right, written otherwise: indexing with None, torch.all over dim 1, logical_or."""
    reward = (prev_dist - dist)[:, :, None]
    terminated = torch.all(dist < goal_radius, dim=1)[:, None]
    truncated = (step_count >= max_steps)[:, None]
    return reward, terminated, truncated, torch.logical_or(terminated, truncated)


@pytest.mark.parametrize(
    ("name", "right"),
    [
        ("team_return", team_return_as_a_tensor),
        ("returns_to_go", returns_to_go_with_where),
        ("step_outcome", step_outcome_otherwise),
    ],
)
def test_a_right_answer_written_otherwise_passes(name, right):
    result = exercises.assess(name, right)
    assert result.passed, result.message


def test_a_misplaced_dimension_is_named_with_its_entry():
    message = exercises.assess("step_outcome", agent_dim_last).message
    assert "differs:  entry 0: shape (2, 1, 3) where (2, 3, 1) is expected" in message, message
