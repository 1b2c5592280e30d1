"""Confidence intervals for evaluation metrics (Student's t, the percentile bootstrap, Wilson's
interval for a rate, Welch's interval for a difference) and the power of a comparison.

Feed them one number per independent unit: per-episode values (from
:func:`mingle.evaluate_episodes`) when the question is how well *this* trained team does,
or one mean per training seed when the question is how well the *training recipe* does.
Episodes of one team are not independent draws of the recipe: pooling the episodes of
several seeds into one interval describes only those particular teams, far too narrowly for
a claim about the recipe.

    per = mingle.evaluate_episodes(team, env, n_episodes=100)
    mingle.judging.t_interval(per["success_rate"])         # Interval(mean, low, high)
    mingle.judging.bootstrap_ci(per["success_rate"], seed=0)
    mingle.judging.wilson_interval(int(per["success_rate"].sum()), 100)   # the rate, from the count

Comparing two recipes (one value per seed and arm): :func:`welch_interval` for the difference
in means, and :func:`detectable_difference`, :func:`power`, :func:`seeds_per_arm` for what a
comparison with that many seeds can detect at all.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from numbers import Integral, Real
from typing import NamedTuple

import numpy as np
import torch

MAX_DOF = 1_000_000  # beyond this the t and normal quantiles agree to about 1e-6
CONFIDENCE = 0.95  # the level of every interval the kit states unless told otherwise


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


def t_critical(confidence: float = CONFIDENCE, dof: int = 1) -> float:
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


def t_interval(values: torch.Tensor | np.ndarray | Sequence[float], confidence: float = CONFIDENCE) -> Interval:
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
    confidence: float = CONFIDENCE,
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


# ---------------------------------------------------------------- rates: the Wilson score interval
def _z_critical(confidence: float) -> float:
    """The two-sided normal critical value ``z*``: ``P(|Z| < z*) = erf(z* / sqrt(2)) = confidence``."""
    lo, hi = 0.0, 40.0  # erf(40 / sqrt 2) is 1 to double precision
    for _ in range(200):
        mid = (lo + hi) / 2
        if math.erf(mid / math.sqrt(2)) < confidence:
            lo = mid
        else:
            hi = mid
        if hi - lo <= 1e-15 * hi:
            break
    return (lo + hi) / 2


def _count(value: int, name: str, low: int, high: str = "") -> int:
    if isinstance(value, bool) or not isinstance(value, Integral) or value < low:
        raise ValueError(f"{name} must be an integer >= {low}{high}, got {value!r}")
    return int(value)


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> Interval:
    """Wilson score interval for a rate: ``successes`` out of ``n`` trials (episodes).

    ``mean`` is the observed rate ``p = successes / n``; the ends solve
    ``|p - q| = z* sqrt(q (1 - q) / n)`` for ``q``, i.e. ``(p + z²/2n -+ z sqrt(p(1-p)/n + z²/4n²)) / (1 + z²/n)``.
    Unlike ``p -+ z sqrt(p (1 - p) / n)`` it stays inside [0, 1] and keeps a width at 0 and n
    successes, where the observed spread is zero but the rate is not known exactly.

    >>> wilson_interval(0, 10)                 # no successes in 10 episodes: up to 28% is plausible
    Interval(mean=0.0, low=0.0, high=0.2775...)
    >>> round(wilson_interval(45, 100).low, 4), round(wilson_interval(45, 100).high, 4)
    (0.3561, 0.5476)
    """
    _check_confidence(confidence)
    n = _count(n, "n", 1)
    successes = _count(successes, "successes", 0, f" and <= n = {n}")
    if successes > n:
        raise ValueError(f"successes must be an integer >= 0 and <= n = {n}, got {successes!r}")
    p, z2 = successes / n, _z_critical(confidence) ** 2
    centre = (p + z2 / (2 * n)) / (1 + z2 / n)
    half = math.sqrt(z2 * (p * (1 - p) / n + z2 / (4 * n * n))) / (1 + z2 / n)
    low = 0.0 if successes == 0 else max(0.0, centre - half)  # exact ends where rounding would leave 1e-17
    high = 1.0 if successes == n else min(1.0, centre + half)
    return Interval(p, low, high)


# ---------------------------------------------------------------- two arms: Welch's interval and power
def _welch_dof(var_a: float, var_b: float, n_a: int, n_b: int) -> int:
    """Welch-Satterthwaite degrees of freedom, rounded down (conservative), in ``[min n - 1, n_a + n_b - 2]``."""
    u, v = var_a / n_a, var_b / n_b
    dof = (u + v) ** 2 / (u * u / (n_a - 1) + v * v / (n_b - 1))
    return max(min(n_a, n_b) - 1, math.floor(dof + 1e-9))


def welch_interval(
    a: torch.Tensor | np.ndarray | Sequence[float],
    b: torch.Tensor | np.ndarray | Sequence[float],
    confidence: float = CONFIDENCE,
) -> Interval:
    """Welch's t confidence interval for ``mean(a) - mean(b)``, two groups of at least 2 values.

    ``d +- t* sqrt(s_a² / n_a + s_b² / n_b)`` with ``t*`` at the Welch-Satterthwaite degrees
    of freedom rounded down (a slightly wider, conservative interval). The groups may differ
    in size and spread; use one value per training seed to compare two training recipes.

    >>> welch_interval([0.8, 0.9, 1.0], [0.5, 0.6, 0.7])    # 0.3 apart, s = 0.1 each: 0.3 +- 2.776 x 0.0816
    Interval(mean=0.3000..., low=0.0733..., high=0.5266...)
    """
    _check_confidence(confidence)
    x, y = _values(a, "a"), _values(b, "b")
    n_a, n_b = x.numel(), y.numel()
    var_a, var_b = x.var(correction=1).item(), y.var(correction=1).item()
    diff = x.mean().item() - y.mean().item()
    if var_a + var_b == 0:
        return Interval(diff, diff, diff)
    h = t_critical(confidence, _welch_dof(var_a, var_b, n_a, n_b)) * math.sqrt(var_a / n_a + var_b / n_b)
    return Interval(diff, diff - h, diff + h)


TESTS = ("welch", "student")


def _check_power_args(sigma: float, n_per_arm: int, alpha: float, test: str, simulations: int, seed: int) -> int:
    if isinstance(sigma, bool) or not isinstance(sigma, Real) or not 0 < sigma < math.inf:
        raise ValueError(f"sigma must be a finite number > 0 (the seed-to-seed standard deviation), got {sigma!r}")
    n = _count(n_per_arm, "n_per_arm", 2, " (seeds per arm; a t test needs a spread)")
    if isinstance(alpha, bool) or not isinstance(alpha, Real) or not 0 < alpha < 1:
        raise ValueError(f"alpha must be a number in (0, 1), e.g. 0.05, got {alpha!r}")
    if test not in TESTS:
        raise ValueError(f"test must be one of {TESTS}, got {test!r}")
    _count(simulations, "simulations", 1000)
    if isinstance(seed, bool) or not isinstance(seed, Integral):
        raise ValueError(f"seed must be an integer, got {seed!r}")
    return n


def _rejection_terms(n: int, alpha: float, test: str, simulations: int, seed: int) -> tuple[torch.Tensor, float]:
    """Per simulated experiment with sigma = 1: the test's threshold on ``|mean_a - mean_b|``
    (``t* x standard error``, which depends only on the two sample variances), and the
    standard deviation ``sqrt(2 / n)`` of the difference in means that is averaged over exactly."""
    rng = np.random.default_rng(seed)
    var_a, var_b = rng.chisquare(n - 1, (2, simulations)) / (n - 1)  # sample variances, sigma = 1
    if test == "student":
        dof = np.full(simulations, 2 * n - 2)
        se = np.sqrt((var_a + var_b) / 2 * (2 / n))
    else:
        u, v = var_a / n, var_b / n
        dof = np.maximum(n - 1, np.floor((u + v) ** 2 * (n - 1) / (u * u + v * v) + 1e-9)).astype(int)
        se = np.sqrt(u + v)
    values, index = np.unique(dof, return_inverse=True)  # one critical value per distinct dof
    crit = np.array([t_critical(1 - alpha, int(k)) for k in values])[index] * se
    return torch.from_numpy(crit), math.sqrt(2 / n)


@contextmanager
def _one_thread() -> Iterator[None]:
    """Run torch on one thread: on vectors of this size more threads only add overhead, and on a
    busy machine waking them costs far more than the work (20 ms instead of 0.1 ms per call)."""
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


def _power(difference: float, crit: torch.Tensor, tau: float) -> float:
    """P(reject) averaged over the simulated variances: the normal difference in means,
    centred on ``difference`` with sd ``tau``, falls outside ``[-crit, crit]``."""
    d = abs(difference)
    return (torch.special.ndtr((d - crit) / tau) + torch.special.ndtr((-d - crit) / tau)).mean().item()


def power(
    difference: float,
    sigma: float,
    n_per_arm: int,
    alpha: float = 0.05,
    test: str = "welch",
    simulations: int = 20_000,
    seed: int = 0,
) -> float:
    """The probability that a two-sided t test at level ``alpha`` finds a true ``difference``
    in means between two arms of ``n_per_arm`` seeds each, both with standard deviation ``sigma``.

    ``difference`` and ``sigma`` in the metric's units (e.g. success rate). ``test``: ``"welch"``
    (as :func:`welch_interval`: unequal variances allowed, degrees of freedom rounded down) or
    ``"student"`` (pooled variance, ``2n - 2`` degrees of freedom). Computed by simulation,
    with normal seed values: ``simulations`` pairs of sample variances are drawn (chi-square,
    seeded by ``seed``), and for each the chance that the normal difference in means crosses
    the test's threshold is exact, so the estimate is smooth in ``difference`` and accurate
    to about 0.002. ``power(0, ...)`` is ``alpha`` for Student's test and a little under it
    for Welch's (0.041 for 5 seeds per arm at ``alpha = 0.05``), whose rounded-down degrees of
    freedom make it conservative.

    >>> round(power(0.10, 0.08, 11, test="student"), 3)    # 11 seeds per arm: just under 80%
    0.796
    >>> power(0.10, 0.08, 5) < 0.5                          # 5 seeds per arm miss it more often than not
    True
    """
    if isinstance(difference, bool) or not isinstance(difference, Real) or not math.isfinite(difference):
        raise ValueError(f"difference must be a finite number, got {difference!r}")
    n = _check_power_args(sigma, n_per_arm, alpha, test, simulations, seed)
    crit, tau = _rejection_terms(n, alpha, test, simulations, seed)
    with _one_thread():
        return _power(difference / sigma, crit, tau)


def _check_target(target: float, alpha: float) -> None:
    if isinstance(target, bool) or not isinstance(target, Real) or not alpha < target < 1:
        raise ValueError(f"power must be a number in (alpha, 1) = ({alpha}, 1), e.g. 0.8, got {target!r}")


def detectable_difference(
    sigma: float,
    n_per_arm: int,
    power: float = 0.8,
    alpha: float = 0.05,
    test: str = "welch",
    simulations: int = 20_000,
    seed: int = 0,
) -> float:
    """The smallest true difference in means that the two-sided t test with ``n_per_arm``
    seeds per arm and seed spread ``sigma`` detects with probability ``power`` at level ``alpha``.

    Same units as ``sigma``. Solves :func:`power` ``= power`` (Newton's method) on the same
    simulated variances, so the answer is exact for them and proportional to ``sigma``.
    A smaller difference may be real but will often be missed: "no significant difference"
    from few seeds is no evidence that the arms are alike.

    >>> round(detectable_difference(0.08, 5), 3)            # 5 seeds per arm, seed sd 0.08
    0.17
    >>> round(detectable_difference(0.08, 5, test="student"), 3)
    0.162
    """
    n = _check_power_args(sigma, n_per_arm, alpha, test, simulations, seed)
    _check_target(power, alpha)
    crit, tau = _rejection_terms(n, alpha, test, simulations, seed)
    with _one_thread():
        return sigma * _solve(power, crit, tau)


def _solve(target: float, crit: torch.Tensor, tau: float) -> float:
    """The difference (in units of sigma) at which :func:`_power` reaches ``target``."""
    lo, hi = 0.0, 1.0  # power rises with the difference
    while _power(hi, crit, tau) < target:
        lo, hi = hi, 2 * hi
    d = (lo + hi) / 2
    for _ in range(200):  # Newton's method, kept inside [lo, hi] by bisection
        gap = _power(d, crit, tau) - target
        if gap < 0:
            lo = d
        else:
            hi = d
        if abs(gap) < 1e-10 or hi - lo <= 1e-12 * hi:
            break
        slope = (
            (torch.exp(-(((d - crit) / tau) ** 2) / 2) - torch.exp(-(((d + crit) / tau) ** 2) / 2)).mean().item()
        ) / (tau * math.sqrt(2 * math.pi))
        step = d - gap / slope if slope > 0 else lo - 1.0
        d = step if lo < step < hi else (lo + hi) / 2
    return d


def seeds_per_arm(
    difference: float,
    sigma: float,
    power: float = 0.8,
    alpha: float = 0.05,
    test: str = "welch",
    simulations: int = 20_000,
    seed: int = 0,
    max_n: int = 10_000,
) -> int:
    """The fewest seeds per arm for which the two-sided t test detects a true ``difference``
    with probability ``power`` (see :func:`power`); ``ValueError`` if that takes more than ``max_n``.

    >>> seeds_per_arm(0.10, 0.08, test="student")   # 11 give 0.796, 12 give 0.833
    12
    """
    if isinstance(difference, bool) or not isinstance(difference, Real) or not 0 < abs(difference) < math.inf:
        raise ValueError(f"difference must be a finite number other than 0, got {difference!r}")
    _check_power_args(sigma, 2, alpha, test, simulations, seed)
    _check_target(power, alpha)
    max_n = _count(max_n, "max_n", 2)

    def enough(n: int) -> bool:
        crit, tau = _rejection_terms(n, alpha, test, simulations, seed)
        with _one_thread():
            return _power(difference / sigma, crit, tau) >= power

    hi = 2
    while not enough(hi):
        if hi >= max_n:
            raise ValueError(f"a difference of {difference} with sigma {sigma} needs more than max_n = {max_n} seeds")
        hi = min(2 * hi, max_n)
    lo = max(1, hi // 2)  # enough(lo) is False, or lo = 1 < 2
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if enough(mid):
            hi = mid
        else:
            lo = mid
    return hi
