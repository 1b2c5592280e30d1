"""Chapter 1 exercises: best responses in a matrix game, and counting a Dec-POMDP agent's policies."""

from __future__ import annotations

import torch
from torch import Tensor

from .core import Case, Exercise, register


def best_response(payoff: Tensor, opponent: Tensor) -> int:
    """The row player's best reply (a row index) to the column player's mixed strategy."""
    return int(torch.argmax(payoff @ opponent))


register(
    Exercise(
        "best_response",
        best_response,
        (
            Case((torch.tensor([[1.0, 0.0], [0.0, 2.0]]), torch.tensor([0.5, 0.5])), "coordination game"),
            Case((torch.tensor([[3.0, 0.0], [5.0, 1.0]]), torch.tensor([1.0, 0.0])), "prisoner's dilemma"),
            Case((torch.tensor([[0.0, 1.0, 2.0], [2.0, 1.0, 0.0]]), torch.tensor([0.2, 0.3, 0.5])), "3 columns"),
            Case((torch.tensor([[1.0, -1.0], [-1.0, 1.0]]), torch.tensor([0.3, 0.7])), "matching pennies"),
            Case((torch.tensor([[0.0, 0.0], [1.0, -1.0], [2.0, -3.0]]), torch.tensor([0.8, 0.2])), "3 rows"),
        ),
        where="the expected payoff of each of the row player's actions against the column player's mix",
        hint="the expected payoff of each row is payoff @ opponent; return the index of the largest as an int",
    )
)


def n_policies(n_actions: int, n_observations: int, horizon: int) -> int:
    """Deterministic history-based policies of one Dec-POMDP agent over ``horizon`` decisions.

    The agent observes before every decision (as after a TorchRL reset), so at decision
    ``t = 0, ..., horizon - 1`` its history holds ``t + 1`` observations and can be any of
    ``n_observations ** (t + 1)`` sequences; a policy picks one of ``n_actions`` for each.
    """
    histories = sum(n_observations ** (t + 1) for t in range(horizon))
    return n_actions**histories


register(
    Exercise(
        "n_policies",
        n_policies,
        (
            Case((2, 2, 1), "one decision: memory cannot help yet"),
            Case((2, 2, 2), "two decisions"),
            Case((3, 2, 3), "three actions, three decisions"),
            Case((2, 1, 4), "a single observation"),
            Case((2, 3, 2), "three observations"),
        ),
        where="how many observation histories the agent can have at each decision, and what a policy assigns to each",
        hint=(
            "count the histories first: n_observations ** (t + 1) of them at decision t, summed over "
            "t = 0, ..., horizon - 1; each gets its own action, so raise n_actions to that count"
        ),
    )
)
