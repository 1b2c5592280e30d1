"""Judging a comparison of training recipes ("arms"): per arm the mean over seeds with its
t-interval and the Wilson interval of all episodes pooled, the difference between two arms with
Welch's interval and the difference those seeds could detect at all, and the text and the cost
table of a results file (``mingle/results/<name>.json``, see :func:`mingle.judging.run_comparison`)."""

from __future__ import annotations

import math
import statistics

from ..training.evaluation import ACTIONS
from .results import benchmark_results, results_folder
from .stats import CONFIDENCE, detectable_difference, t_interval, welch_interval, wilson_interval

METRICS = ("success_rate", "collision_free_rate")  # the metrics a team is judged by: 0/1 per episode, Wilson applies
POWER, ALPHA = 0.8, 0.05  # the power and the level at which a comparison states what it could detect


def _spread(values: list[float]) -> float | None:
    return statistics.stdev(values) if len(values) >= 2 else None


def both_ways(records: list[dict], metric: str = "success_rate") -> float:
    """The mean over ``records`` (one per seed) of ``metric`` with sampled actions and by the
    mode, equally weighted: the single score pilot rules pick by.

    >>> both_ways([{"evaluation": {"sampled": {"success_rate": 0.9}, "mode": {"success_rate": 0.7}}}])
    0.8
    """
    return statistics.fmean(r["evaluation"][w][metric] for r in records for w in ("sampled", "mode"))


def summarize_arm(records: list[dict], episodes: int, confidence: float = CONFIDENCE) -> dict:
    """Per way of acting and metric: the mean over seeds, its t-interval over seeds and the
    seed standard deviation (``None`` with one seed), and the Wilson interval of every episode
    of every seed pooled (which describes these teams, not the recipe: it is much narrower)."""
    out: dict = {"seeds": len(records)}
    for actions in ACTIONS:
        out[actions] = {}
        for metric in METRICS:
            values = [r["evaluation"][actions][metric] for r in records]
            t = t_interval(values, confidence) if len(values) >= 2 else None
            successes = sum(round(v * episodes) for v in values)  # each value is a share of `episodes` 0/1 outcomes
            total = episodes * len(values)
            pooled = wilson_interval(successes, total, confidence)
            out[actions][metric] = {
                "mean": statistics.fmean(values),
                "t_interval": [t.low, t.high] if t else None,
                "seed_std": _spread(values),
                "pooled": {"rate": pooled.mean, "low": pooled.low, "high": pooled.high, "successes": successes},
            }
            out[actions][metric]["pooled"]["episodes"] = total
    return out


def compare_arms(
    name_a: str, a: list[dict], name_b: str, b: list[dict], metric: str = "success_rate", confidence: float = CONFIDENCE
) -> dict:
    """``mean(a) - mean(b)`` of ``metric`` over seeds, per way of acting: Welch's interval, the
    pooled seed standard deviation, and the smallest difference a two-sided Welch test with
    these seeds detects with 80% power at level 0.05 given that spread (``None`` where it cannot
    be computed: fewer than 2 seeds per arm, or no spread at all)."""
    out: dict = {"arms": [name_a, name_b], "metric": metric, "confidence": confidence}
    out |= {"power": POWER, "alpha": ALPHA, "test": "welch"}
    for actions in ACTIONS:
        x = [r["evaluation"][actions][metric] for r in a]
        y = [r["evaluation"][actions][metric] for r in b]
        n, diff = min(len(x), len(y)), statistics.fmean(x) - statistics.fmean(y)
        row: dict = {"difference": diff, "welch_interval": None, "seed_std": None, "seeds_per_arm": n}
        row["detectable_difference"] = None
        if n < 2:
            row["statement"] = f"{n} seed(s) per arm: no interval and no power without a seed-to-seed spread"
            out[actions] = row
            continue
        w = welch_interval(x, y, confidence)
        sigma = math.sqrt(
            ((len(x) - 1) * statistics.variance(x) + (len(y) - 1) * statistics.variance(y)) / (len(x) + len(y) - 2)
        )
        row |= {"welch_interval": [w.low, w.high], "seed_std": sigma}
        observed = f"observed {name_a} - {name_b} = {diff:+.3f} [{w.low:+.3f}, {w.high:+.3f}] ({confidence:.0%} Welch)"
        if sigma == 0:
            row["statement"] = f"{observed}; no seed-to-seed spread at all, so no power to state"
        else:
            detectable = detectable_difference(sigma, n, POWER, ALPHA, test="welch")
            row["detectable_difference"] = detectable
            row["statement"] = (
                f"with {n} seeds per arm and seed spread {sigma:.3f}, a difference in {metric} of {detectable:.3f} "
                f"is detected with {POWER:.0%} power (two-sided Welch t test, alpha {ALPHA}); {observed}"
            )
        out[actions] = row
    return out


def comparison_summary(results: dict) -> str:
    """The per-arm table (mean over seeds and its t-interval, per way of acting) and the
    comparison's statements, as text.

    >>> print(comparison_summary(benchmark_results("mappo_vs_ippo")).splitlines()[1].split()[:2])
    ['mappo', 'sampled']
    """
    lines = [f"{results['frames_per_run']:,} frames per run, {results['episodes']} evaluation episodes per seed"]
    for arm, data in results["arms"].items():
        for actions in ACTIONS:
            cells = []
            for metric in METRICS:
                row = data["summary"][actions][metric]
                interval = "" if row["t_interval"] is None else " [{:.3f}, {:.3f}]".format(*row["t_interval"])
                cells.append(f"{metric} {row['mean']:.3f}{interval}")
            lines.append(f"  {arm:<10} {actions:<8} " + "   ".join(cells))
    if results["comparison"]:
        for actions in ACTIONS:
            lines.append(f"  {actions}: {results['comparison'][actions]['statement']}")
    return "\n".join(lines)


def compute_rows(names: list[str] | None = None) -> list[dict]:
    """What each shipped comparison cost: per results file (``mingle/results/<name>.json`` in
    the format of :func:`mingle.judging.run_comparison`) and arm, the seeds, the frames per run and the
    wall minutes per run (fewest and most over seeds), with the machine and the command.
    ``names``: which files (default: every comparison shipped)."""
    if names is None:
        names = sorted(p.stem for p in results_folder().glob("*.json"))
    rows = []
    for name in names:
        results = benchmark_results(name)
        if not isinstance(results.get("arms"), dict) or "frames_per_run" not in results:
            continue  # not a comparison (e.g. a speed measurement)
        for arm, data in results["arms"].items():
            minutes = [s["wall_s"] / 60 for s in data["seeds"]]
            rows.append(
                {
                    "comparison": name,
                    "arm": arm,
                    "seeds": len(minutes),
                    "frames_per_run": results["frames_per_run"],
                    "minutes_min": min(minutes),
                    "minutes_max": max(minutes),
                    "machine": results.get("machine", ""),
                    "threads": results.get("threads"),
                    "command": results.get("command", ""),
                    "conditions": results.get("conditions", ""),
                }
            )
    return rows


def compute_table(names: list[str] | None = None) -> str:
    """:func:`compute_rows` as a Markdown table (minutes per run on the machine each file names).

    >>> print(compute_table(["time_to_competence"]).splitlines()[0])
    | comparison | arm | seeds | frames per run | minutes per run (fastest–slowest seed) | command |
    """
    lines = [
        "| comparison | arm | seeds | frames per run | minutes per run (fastest–slowest seed) | command |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    for r in compute_rows(names):
        span = f"{r['minutes_min']:.1f}" if r["seeds"] == 1 else f"{r['minutes_min']:.1f}–{r['minutes_max']:.1f}"
        lines.append(
            f"| `{r['comparison']}` | {r['arm']} | {r['seeds']} | {r['frames_per_run'] / 1e6:.2f}M | {span} | "
            f"`{r['command']}` |"
        )
    return "\n".join(lines)


def paired_differences(first: list[dict], second: list[dict], metrics: tuple[str, ...]) -> dict:
    """Per way of acting and metric: the per-seed differences ``second - first`` of the same
    seeds judged twice (e.g. sensed noisy minus sensed clean), their mean and t-interval over
    seeds (``None`` with one seed). Seed records pair in order; a count mismatch is a ``ValueError``."""
    out: dict = {}
    for actions in ACTIONS:
        out[actions] = {}
        for metric in metrics:
            diffs = [
                b["evaluation"][actions][metric] - a["evaluation"][actions][metric]
                for a, b in zip(first, second, strict=True)
            ]
            t = t_interval(diffs) if len(diffs) >= 2 else None
            out[actions][metric] = {
                "per_seed": diffs,
                "mean": statistics.fmean(diffs),
                "t_interval": [t.low, t.high] if t else None,
            }
    return out
