"""Confidence intervals for evaluation metrics: Student's t and the percentile bootstrap.

Feed them one number per independent unit: per-episode values (from
:func:`mingle.evaluate_episodes`) when the question is how well *this* trained team does,
or one mean per training seed when the question is how well the *training recipe* does.
Episodes of one team are not independent draws of the recipe: pooling the episodes of
several seeds into one interval describes only those particular teams, far too narrowly for
a claim about the recipe.

    per = mingle.evaluate_episodes(team, env, n_episodes=100)
    mingle.t_interval(per["success_rate"])         # Interval(mean, low, high)
    mingle.bootstrap_ci(per["success_rate"], seed=0)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from numbers import Integral, Real
from typing import NamedTuple

import numpy as np
import torch

MAX_DOF = 1_000_000  # beyond this the t and normal quantiles agree to about 1e-6


class Interval(NamedTuple):
    """A mean and a two-sided confidence interval ``[low, high]`` around it (units of the data)."""

    mean: float
    low: float
    high: float

    @property
    def half_width(self) -> float:
        """Half the interval's width; for a t-interval, the distance from the mean to either end."""
        return (self.high - self.low) / 2

    def __str__(self) -> str:
        return f"{self.mean:.3g} [{self.low:.3g}, {self.high:.3g}]"


def _values(values: torch.Tensor | np.ndarray | Sequence[float], name: str = "values") -> torch.Tensor:
    """``values`` as a float64 tensor [n] with n >= 2 finite entries, or a ValueError saying why not."""
    x = torch.as_tensor(np.asarray(values, dtype=np.float64) if not isinstance(values, torch.Tensor) else values)
    x = x.detach().to("cpu", torch.float64)
    if x.dim() != 1:
        raise ValueError(f"{name} must be one-dimensional (one value per episode or seed), got shape {tuple(x.shape)}")
    if x.numel() < 2:
        raise ValueError(f"{name} needs at least 2 values for an interval, got {x.numel()}")
    if not torch.isfinite(x).all():
        raise ValueError(f"{name} must be finite; drop missing values first, e.g. x[~x.isnan()]")
    return x


def _check_confidence(confidence: float) -> None:
    if isinstance(confidence, bool) or not isinstance(confidence, Real) or not 0 < confidence < 1:
        raise ValueError(f"confidence must be a number in (0, 1), e.g. 0.95, got {confidence!r}")


def _t_coverage(t: float, dof: int) -> float:
    """P(|T| < t) for Student's t with ``dof`` degrees of freedom, in closed form
    (Abramowitz and Stegun 26.7.3-4): a finite sum of powers of cos(atan(t / sqrt(dof)))."""
    theta = math.atan(t / math.sqrt(dof))
    c2, s = math.cos(theta) ** 2, math.sin(theta)
    if dof % 2 == 0:  # s * (1 + 1/2 c^2 + 1*3/(2*4) c^4 + ...), dof/2 terms
        k = np.arange(1, dof // 2, dtype=np.float64)
        return s * (1.0 + np.cumprod(c2 * (2 * k - 1) / (2 * k)).sum())
    c = math.sqrt(c2)  # odd: 2/pi * (theta + s * (c + 2/3 c^3 + 2*4/(3*5) c^5 + ...))
    k = np.arange(1, (dof - 1) // 2, dtype=np.float64)
    total = c * (1.0 + np.cumprod(c2 * (2 * k) / (2 * k + 1)).sum()) if dof > 1 else 0.0
    return 2 / math.pi * (theta + s * total)


def t_critical(confidence: float = 0.95, dof: int = 1) -> float:
    """The two-sided critical value ``t*`` of Student's t: ``P(|T| < t*) = confidence``.

    ``dof``: degrees of freedom, ``n - 1`` for a mean of ``n`` values. For example
    ``t_critical(0.95, 2) = 4.303`` (3 seeds) and ``t_critical(0.95, 99) = 1.984`` (100
    episodes); it tends to the normal's 1.960 as ``dof`` grows.
    """
    _check_confidence(confidence)
    if isinstance(dof, bool) or not isinstance(dof, Integral) or dof < 1:
        raise ValueError(f"dof must be an integer >= 1 (n - 1 for n values), got {dof!r}")
    dof = min(int(dof), MAX_DOF)
    lo, hi = 0.0, 1.0
    while _t_coverage(hi, dof) < confidence:  # bracket the root; coverage rises with t
        lo, hi = hi, 2 * hi
    for _ in range(200):  # bisection to machine precision
        mid = (lo + hi) / 2
        if _t_coverage(mid, dof) < confidence:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-12 * hi:
            break
    return (lo + hi) / 2


def t_interval(values: torch.Tensor | np.ndarray | Sequence[float], confidence: float = 0.95) -> Interval:
    """Student's t confidence interval for the mean of ``values`` [n], n >= 2.

    ``mean +- t* s / sqrt(n)`` with ``s`` the sample standard deviation (n - 1 in the
    denominator) and ``t* = t_critical(confidence, n - 1)``. It assumes independent values
    whose mean is roughly normal: good for a few seed means, and for many episodes.
    """
    _check_confidence(confidence)
    x = _values(values)
    n = x.numel()
    mean, sem = x.mean().item(), x.std(correction=1).item() / math.sqrt(n)
    h = t_critical(confidence, n - 1) * sem
    return Interval(mean, mean - h, mean + h)


def bootstrap_ci(
    values: torch.Tensor | np.ndarray | Sequence[float],
    confidence: float = 0.95,
    n_resamples: int = 10_000,
    seed: int = 0,
) -> Interval:
    """Percentile bootstrap confidence interval for the mean of ``values`` [n], n >= 2.

    Draws ``n_resamples`` resamples of n values with replacement (all at once, in chunks of
    a few million draws), takes each resample's mean, and returns the central ``confidence``
    share of those means. It makes no normality assumption, but with few values (a handful
    of seeds) it is too narrow: a resample cannot spread wider than the values themselves.
    ``seed`` fixes the resamples, so the interval is reproducible.
    """
    _check_confidence(confidence)
    x = _values(values)
    if isinstance(n_resamples, bool) or not isinstance(n_resamples, Integral) or n_resamples < 100:
        raise ValueError(f"n_resamples must be an integer >= 100, got {n_resamples!r}")
    if isinstance(seed, bool) or not isinstance(seed, Integral):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    n = x.numel()
    gen = torch.Generator().manual_seed(int(seed))
    chunk = max(1, 4_000_000 // n)  # resamples per chunk: bounds the index matrix at ~32 MB
    sizes = [min(chunk, n_resamples - i) for i in range(0, n_resamples, chunk)]
    means = torch.cat([x[torch.randint(n, (size, n), generator=gen)].mean(1) for size in sizes])
    alpha = 1 - confidence
    low, high = torch.quantile(means, torch.tensor([alpha / 2, 1 - alpha / 2], dtype=torch.float64)).tolist()
    return Interval(x.mean().item(), low, high)
