"""Chapter 9 exercise: the safety filter's speed cap from the free distance ahead."""

from __future__ import annotations

import torch
from torch import Tensor

from .core import Case, Exercise, register


def speed_cap(free: Tensor, margin: float, gain: float, v_max: float) -> Tensor:
    """The highest forward speed (m/s) the filter allows: ``min(v_max, gain * max(free - margin, 0))``
    for free distances ``free`` (m) ahead of the body, ``margin`` (m) and ``gain`` (1/s)."""
    return (gain * (free - margin).clamp_min(0.0)).clamp_max(v_max)


_T = torch.tensor
register(
    Exercise(
        "speed_cap",
        speed_cap,
        (
            Case((_T([2.0, 1.0]), 0.1, 2.0, 0.22), "far from everything: the top speed"),
            Case((_T([0.15, 0.2, 0.1]), 0.1, 2.0, 0.22), "close: linear in the distance beyond the margin"),
            Case((_T([0.05, 0.0]), 0.1, 2.0, 0.22), "inside the margin: stop, never reverse"),
            Case((_T([0.3, 0.5]), 0.05, 0.5, 0.26), "another margin, gain and robot"),
        ),
        where="the cap inside the margin (it may not go negative) and far from everything (the top speed)",
        hint="subtract the margin, clamp at 0 (inside the margin the cap is 0, not negative), multiply by "
        "the gain, and never exceed v_max",
    )
)
