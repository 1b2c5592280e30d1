"""Chapter 8 exercises: a t-interval for a mean, with the critical value given, and Wilson's
interval for a rate; and the symptoms a training run shows in its diagnostics."""

from __future__ import annotations

import math
import statistics

import torch
from torch import Tensor

from .core import Case, Exercise, register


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
        where="the sample standard deviation's denominator and the standard error's sqrt(n)",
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
        where="the interval at 0 and at n successes: Wilson's is not a point there",
        hint="centre (p + z²/2n) / (1 + z²/n), half-width z sqrt(p(1-p)/n + z²/4n²) / (1 + z²/n); "
        "p ± z sqrt(p(1-p)/n) is Wald's interval, which shrinks to a point at 0 and n successes",
    )
)


# Reading a run: the rules of thumb behind `symptoms`. With PPO's clip at epsilon = 0.2 a sample's
# ratio may move by about log(1.2) = 0.18 in log space before the clip stops its pull. For small
# moves the KL is about half the mean squared log-ratio, so a KL of 0.05 means a typical
# log-ratio of sqrt(2 * 0.05) = 0.32: the policy has left the clip band on average. A clip fraction
# above 0.3 says the same from the other side: nearly a third of the samples are past the band.
# The critic's explained variance starts near 0 (an untrained critic predicts a constant); on the
# Mingle worlds it climbs past 0.5 within a few iterations, so a median below 0.2 over the second
# half of a run means the critic never learnt. Entropy has no such rule: the policy's TanhNormal
# has a differential entropy, whose value depends on the action bounds and may go negative, so
# only its course matters (see the chapter).
KL_LIMIT = 0.05  # median approximate KL per iteration above this: steps too large
CLIP_LIMIT = 0.3  # median clip fraction above this: steps too large
EXPLAINED_FLOOR = 0.2  # median explained variance over the second half below this: critic not learning


def symptoms(history: list[dict]) -> set[str]:
    """The symptoms a run's ``history`` (``mingle.judging.read_run(folder).history``: one dict per
    iteration) shows: ``"step too large"`` when the median ``kl_approx`` over all iterations
    exceeds ``KL_LIMIT`` or the median ``clip_fraction`` exceeds ``CLIP_LIMIT``; ``"critic not
    learning"`` when the median ``explained_variance`` over the second half of the iterations
    (``history[len(history) // 2:]``) is below ``EXPLAINED_FLOOR``. Medians, so that one odd
    iteration neither raises nor hides a flag."""
    found = set()
    kl = statistics.median(row["kl_approx"] for row in history)
    clip = statistics.median(row["clip_fraction"] for row in history)
    if kl > KL_LIMIT or clip > CLIP_LIMIT:
        found.add("step too large")
    late = history[len(history) // 2 :]
    if statistics.median(row["explained_variance"] for row in late) < EXPLAINED_FLOOR:
        found.add("critic not learning")
    return found


def _history(kl: list[float], clip: list[float], explained: list[float]) -> list[dict]:
    """A made-up history with only the three columns ``symptoms`` reads."""
    return [
        {"kl_approx": k, "clip_fraction": c, "explained_variance": e}
        for k, c, e in zip(kl, clip, explained, strict=True)
    ]


_HEALTHY_EV = [0.02, 0.08, 0.12, 0.16, 0.19, 0.55, 0.7, 0.78, 0.83]  # starts low, as every critic does
register(
    Exercise(
        "symptoms",
        symptoms,
        (
            Case(
                (
                    _history(
                        [0.018, 0.014, 0.01, 0.009, 0.009, 0.008, 0.008, 0.007, 0.006],
                        [0.22, 0.18, 0.12, 0.11, 0.11, 0.1, 0.1, 0.09, 0.07],
                        _HEALTHY_EV,
                    ),
                ),
                "a healthy run: the critic starts near 0 and learns",
            ),
            Case(
                (
                    _history(
                        [0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.5],
                        [0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.6],
                        _HEALTHY_EV,
                    ),
                ),
                "one odd iteration (the last) is not a symptom",
            ),
            Case(
                (
                    _history(
                        [0.21, 0.09, 0.12, 0.08, 0.15, 0.11, 0.3, 0.07, 0.1],
                        [0.46, 0.33, 0.38, 0.35, 0.41, 0.36, 0.5, 0.34, 0.39],
                        _HEALTHY_EV,
                    ),
                ),
                "KL and clip fraction high all run long",
            ),
            Case(
                (
                    _history(
                        [0.03, 0.03, 0.03, 0.04, 0.03, 0.03, 0.04, 0.03],
                        [0.35, 0.32, 0.31, 0.34, 0.33, 0.36, 0.31, 0.32],
                        [0.1, 0.3, 0.5, 0.6, 0.7, 0.7, 0.8, 0.8],
                    ),
                ),
                "a moderate KL, but a third of the samples clipped",
            ),
            Case(
                (_history([0.01] * 8, [0.1] * 8, [0.3, 0.25, 0.1, 0.05, 0.0, -0.1, -0.05, 0.02]),),
                "a critic that looked fine at first and then lost the targets",
            ),
            Case(
                (
                    _history(
                        [0.4, 0.2, 0.3, 0.25, 0.2, 0.3],
                        [0.7, 0.5, 0.6, 0.55, 0.5, 0.6],
                        [-2.0, -0.5, 0.1, 0.15, -0.3, 0.05],
                    ),
                ),
                "both at once",
            ),
        ),
        where="medians, not means; and the iterations the critic rule reads",
        hint="use statistics.median; the step rule looks at every iteration, the critic rule only at "
        "history[len(history) // 2:], since every critic starts near 0",
    )
)


def colleague_recipe(common: list[str]) -> list[str]:
    """The overrides of a colleague's run for the chapter's "diagnose this run" exercise:
    ``common`` plus one change of theirs. Read it only after you have answered."""
    return [*common, "train.lr=1.0e-6"]
