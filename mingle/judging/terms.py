"""Reward terms judged on the failure each is meant to fix: the weight picked on a pilot seed's
training logs, then the term against its world's base arm on its target metric and on success
(``benchmarks/reward_terms.py``)."""

from __future__ import annotations

import csv
import statistics
from pathlib import Path

from ..training.evaluation import ACTIONS
from .comparison import compare_arms


def pick_by_logs(folders: dict[str, Path], metric: str, last: int = 3) -> tuple[str, dict[str, float]]:
    """The candidate (a key of ``folders``, each a run folder) whose ``metric`` is lowest on
    average over its last ``last`` training batches (``progress.csv``), and each one's average."""
    seen = {}
    for name, folder in folders.items():
        with (Path(folder) / "progress.csv").open() as f:
            values = [float(row[metric]) for row in csv.DictReader(f)][-last:]
        seen[name] = statistics.fmean(values)
    return min(seen, key=seen.get), seen


def arm_mean(arm: dict, metric: str) -> float:
    """The mean of ``metric`` over an arm's seeds and both ways of acting."""
    values = [s["evaluation"][a][metric] for s in arm["seeds"] for a in ACTIONS]
    return statistics.fmean(values)


def term_effect(arms: dict, term: str, base: str, target: str, min_gain: float, max_drop: float) -> dict:
    """Arm ``term`` against arm ``base`` of a results file's ``arms``: the relative fall of ``target``
    (lower is better) and the fall in success, each mean over seeds and ways of acting; whether it
    passes (a fall of ``target`` of at least ``min_gain``, of success of at most ``max_drop``); and
    Welch's comparisons of both."""
    a, b = arms[term], arms[base]
    base_target = arm_mean(b, target)
    gain = 1 - arm_mean(a, target) / base_target if base_target > 0 else 0.0
    drop = arm_mean(b, "success_rate") - arm_mean(a, "success_rate")
    return {
        "arm": term,
        "target": target,
        "base_target": base_target,
        "target_reduction": gain,
        "success_drop": drop,
        "passes": gain >= min_gain and drop <= max_drop,
        "target_comparison": compare_arms(term, a["seeds"], base, b["seeds"], target),
        "success_comparison": compare_arms(term, a["seeds"], base, b["seeds"]),
    }


def confirm_into(screen: dict, confirmation: dict, min_gain: float, max_drop: float) -> dict:
    """The screen's results with ``confirmation`` (a results file's fields, on fresh seeds) under
    ``"confirmation"``, holding the effect of every term that passed the screen and was run there."""
    rows = {}
    for name, row in screen.get("terms", {}).items():
        base = f"{row['world']}_base"
        if row["passes"] and {row["arm"], base} <= set(confirmation["arms"]):
            rows[name] = {
                "world": row["world"],
                **term_effect(confirmation["arms"], row["arm"], base, row["target"], min_gain, max_drop),
            }
    return {**screen, "confirmation": {**confirmation, "terms": rows}}
