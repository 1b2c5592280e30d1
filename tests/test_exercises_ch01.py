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
