"""Chapter 1's automatic check: ``best_response`` passes, wrong answers fail with a useful message."""

from __future__ import annotations

import torch

from mingle.exercises import EXERCISES, assess, check, solution
from mingle.exercises.ch01 import best_response


def test_reference_passes_every_case():
    result = assess("best_response", best_response)
    assert result.passed, result.message
    assert result.status == "passed"
    assert f"all {len(EXERCISES['best_response'].cases)} cases passed" in result.message


def test_reference_returns_a_python_int():
    reply = solution("best_response")(torch.tensor([[1.0, 0.0], [0.0, 2.0]]), torch.tensor([0.9, 0.1]))
    assert reply == 0 and isinstance(reply, int)


def test_reference_agrees_with_brute_force_on_random_games():
    gen = torch.Generator().manual_seed(0)
    for _ in range(50):
        payoff = torch.randn(3, 4, generator=gen)
        opponent = torch.rand(4, generator=gen)
        opponent = opponent / opponent.sum()
        values = [float(sum(payoff[i, j] * opponent[j] for j in range(4))) for i in range(3)]
        assert best_response(payoff, opponent) == max(range(3), key=values.__getitem__)


def test_worst_response_fails_and_names_input_expected_and_got():
    def worst_response(payoff, opponent):
        return int(torch.argmin(payoff @ opponent))

    result = assess("best_response", worst_response)
    assert result.status == "failed"
    assert "case 1 of" in result.message and "coordination game" in result.message
    assert "input:" in result.message and "[[1.0, 0.0], [0.0, 2.0]]" in result.message
    assert "expected: 1" in result.message
    assert "got:      0" in result.message


def test_returning_the_best_value_instead_of_its_index_fails():
    def best_value(payoff, opponent):
        return float((payoff @ opponent).max())

    result = assess("best_response", best_value)
    assert result.status == "failed"
    # case 1's best value happens to equal its index (1.0 == 1); case 2 gives it away
    assert "case 2 of" in result.message and "prisoner's dilemma" in result.message
    assert "expected: 1" in result.message and "got:      5.0" in result.message


def test_a_constant_answer_is_caught_by_a_later_case():
    result = assess("best_response", lambda payoff, opponent: 1)
    assert result.status == "failed"
    assert "3 columns" in result.message


def test_a_crash_is_reported_not_raised():
    result = assess("best_response", lambda payoff, opponent: int(torch.argmax(payoff @ opponent[:-1])))
    assert result.status == "failed"
    assert "raised RuntimeError" in result.message


def test_not_implemented_is_reported_and_check_falls_back_to_the_reference(capsys):
    def student(payoff, opponent):
        raise NotImplementedError("exercise: replace this line with your code")

    result = assess("best_response", student)
    assert result.status == "not implemented"
    assert "not implemented" in result.message

    returned = check("best_response", student)
    printed = capsys.readouterr().out
    assert "not implemented yet" in printed
    assert "reference implementation" in printed
    assert returned is solution("best_response")


def test_check_returns_a_passing_function_itself(capsys):
    def mine(payoff, opponent):
        return int(torch.argmax(payoff @ opponent))

    assert check("best_response", mine) is mine
    assert "all" in capsys.readouterr().out


# ---------------------------------------------------------------- n_policies (the Dec-POMDP section)


def test_n_policies_reference_passes_and_counts_by_brute_force():
    from itertools import product

    assert assess("n_policies", solution("n_policies")).passed
    # brute force for 2 actions, 2 observations, 2 decisions: list every history, then every assignment
    histories = [h for t in range(2) for h in product(range(2), repeat=t + 1)]
    assert len(histories) == 6
    assert solution("n_policies")(2, 2, 2) == len(list(product(range(2), repeat=len(histories)))) == 64


def test_a_memoryless_count_fails_once_there_is_a_second_decision():
    result = assess("n_policies", lambda n_actions, n_observations, horizon: n_actions**n_observations)
    assert result.status == "failed"
    assert "case 2 of" in result.message and "two decisions" in result.message
    assert "expected: 64" in result.message and "got:      4" in result.message


def test_counting_only_the_last_decisions_histories_fails():
    result = assess("n_policies", lambda n_actions, n_observations, horizon: n_actions ** (n_observations**horizon))
    assert result.status == "failed"
    assert "case 2 of" in result.message and "expected: 64" in result.message and "got:      16" in result.message


def test_starting_from_the_empty_history_fails_at_once():
    def empty_first(n_actions, n_observations, horizon):  # histories of t, not t + 1, observations
        return n_actions ** sum(n_observations**t for t in range(horizon))

    result = assess("n_policies", empty_first)
    assert result.status == "failed"
    assert "case 1 of" in result.message and "expected: 4" in result.message


def test_a_closed_form_that_divides_by_zero_is_reported_for_one_observation():
    def closed_form(n_actions, n_observations, horizon):
        k = n_observations
        return n_actions ** (k * (k**horizon - 1) // (k - 1))

    result = assess("n_policies", closed_form)
    assert result.status == "failed"
    assert "a single observation" in result.message and "raised ZeroDivisionError" in result.message


# ---------------------------------------------------------------- right answers written otherwise


def best_response_by_loops(payoff, opponent):
    """Right, written otherwise: each row's expected payoff summed by hand, the best index by max."""
    rows, cols = payoff.shape
    values = [sum(float(payoff[i, j]) * float(opponent[j]) for j in range(cols)) for i in range(rows)]
    return max(range(rows), key=values.__getitem__)


def best_response_as_a_tensor(payoff, opponent):
    """Right, written otherwise: the index left as the 0-d tensor that argmax returns."""
    return (payoff * opponent).sum(1).argmax()


def n_policies_closed_form(n_actions, n_observations, horizon):
    """Right, written otherwise: the geometric series in closed form, one observation apart."""
    k = n_observations
    histories = horizon if k == 1 else k * (k**horizon - 1) // (k - 1)
    return n_actions**histories


def test_right_answers_written_otherwise_pass():
    for name, fn in [
        ("best_response", best_response_by_loops),
        ("best_response", best_response_as_a_tensor),
        ("n_policies", n_policies_closed_form),
    ]:
        result = assess(name, fn)
        assert result.passed, result.message


# ---------------------------------------------------------------- hints in tiers, inputs rounded


def test_hints_come_in_tiers_by_failed_attempts_in_the_running_notebook(capsys, monkeypatch):
    import mingle.exercises as ex

    monkeypatch.setattr(ex, "FAILED_ATTEMPTS", {})

    def worst(payoff, opponent):
        return int(torch.argmin(payoff @ opponent))

    printed = []
    for _ in range(4):
        check("best_response", worst)
        printed.append(capsys.readouterr().out)
    first, second, third, fourth = printed
    assert "expected: 1" in first and "look at:" not in first and "hint:" not in first
    assert "tier 1 of 3 (what failed)" in first and "adds where to look" in first
    assert "look at:" in second and "hint:" not in second and "tier 2 of 3" in second
    assert "look at:" in third and "hint:     the expected payoff" in third and "tier 3 of 3" in third
    assert fourth == third, "the fix stays shown after the third failure"
    assert ex.FAILED_ATTEMPTS == {"best_response": 4}
    check("best_response", best_response_by_loops)
    assert ex.FAILED_ATTEMPTS == {"best_response": 4}, "a pass is not a failed attempt"


def test_tiers_count_per_exercise_and_a_result_renders_at_any_tier(monkeypatch, capsys):
    import pytest

    import mingle.exercises as ex

    monkeypatch.setattr(ex, "FAILED_ATTEMPTS", {"best_response": 5})
    check("n_policies", lambda n_actions, n_observations, horizon: 0)
    assert "tier 1 of 3" in capsys.readouterr().out, "another exercise's failures do not count"
    full = assess("n_policies", lambda n_actions, n_observations, horizon: 0)
    assert full.tier == 3 and "hint:" in full.message, "assess gives every tier unless told"
    assert full.at_tier(1).message == assess("n_policies", lambda *a: 0, tier=1).message
    assert "look at:" in full.at_tier(2).message and "hint:" not in full.at_tier(2).message
    with pytest.raises(ValueError, match="tier must be 1 to 3, got 4"):
        assess("n_policies", n_policies_closed_form, tier=4)


def test_feedback_rounds_float32_inputs_and_says_when_only_the_order_differs():
    import mingle.exercises.core as ex

    def wrong_on_pennies(payoff, opponent):  # fails only on the case with float32 0.3 and 0.7
        return 0 if abs(float(opponent[0]) - 0.3) < 1e-6 else best_response(payoff, opponent)

    message = assess("best_response", wrong_on_pennies).message
    assert "matching pennies" in message and "tensor(2,) [0.3, 0.7]" in message, message
    assert "0.30000001192092896" not in message
    assert ex._diagnosis(["state", ("agents", "observation")], [("agents", "observation"), "state"]) == (
        "the same entries in another order: the order matters here"
    )
    assert ex._diagnosis(torch.zeros(2, 1, 3), torch.zeros(2, 3, 1)) == "shape (2, 1, 3) where (2, 3, 1) is expected"
    assert ex._diagnosis(torch.tensor(1.0), 1.0) == "", "a one-number tensor is a number"
