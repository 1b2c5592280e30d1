"""Chapter 8 exercise: a t-interval for a mean, with the critical value given."""

from __future__ import annotations

import math

import torch
from torch import Tensor

from . import Case, Exercise, register


def t_interval(values: Tensor, critical: float) -> Tensor:
    """``[low, high]`` = mean -+ ``critical`` * s / sqrt(n) for ``values`` [n], where ``s`` is
    the sample standard deviation (n - 1 in the denominator)."""
    half = critical * values.std(correction=1) / math.sqrt(values.numel())
    mean = values.mean()
    return torch.stack((mean - half, mean + half))


_T = torch.tensor
register(
    Exercise(
        "t_interval",
        t_interval,
        (
            Case((_T([1.0, 2.0, 3.0, 4.0, 5.0]), 2.776), "five values, t* for 4 degrees of freedom"),
            Case((_T([0.62, 0.71, 0.55]), 4.303), "three seed means: n - 1 matters"),
            Case((_T([1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0]), 2.365), "successes of 8 episodes (0 or 1)"),
            Case((_T([12.5, 12.5, 12.5, 12.5]), 3.182), "no spread, no width"),
        ),
        hint="s = values.std(correction=1) (divide by n - 1), then scale by critical / sqrt(n)",
    )
)
