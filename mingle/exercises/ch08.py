"""Chapter 8 exercises: a t-interval for a mean, with the critical value given, and Wilson's
interval for a rate."""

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


def wilson(successes: int, n: int, z: float) -> tuple[float, float]:
    """Wilson's score interval ``(low, high)`` for a rate of ``successes`` out of ``n``, with the
    normal critical value ``z`` (1.96 for 95%): the rates q with ``|p - q| <= z sqrt(q (1 - q) / n)``."""
    p, z2 = successes / n, z * z
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = z * math.sqrt(p * (1 - p) / n + z2 / (4 * n * n)) / (1 + z2 / n)
    return (max(0.0, centre - half), min(1.0, centre + half))


register(
    Exercise(
        "wilson",
        wilson,
        (
            Case((45, 100, 1.96), "45 of 100 episodes"),
            Case((0, 10, 1.96), "no success in 10 episodes: the rate is not known to be 0"),
            Case((200, 200, 1.96), "every one of 200 episodes: the rate is not known to be 1"),
            Case((3, 8, 2.576), "3 of 8, a 99% interval"),
        ),
        hint="centre (p + z²/2n) / (1 + z²/n), half-width z sqrt(p(1-p)/n + z²/4n²) / (1 + z²/n); "
        "p ± z sqrt(p(1-p)/n) is Wald's interval, which shrinks to a point at 0 and n successes",
    )
)
