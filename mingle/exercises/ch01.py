"""Chapter 1 exercises: best responses in a matrix game."""

from __future__ import annotations

import torch
from torch import Tensor

from . import Case, Exercise, register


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
        hint="the expected payoff of each row is payoff @ opponent; return the index of the largest as an int",
    )
)
