"""Reproducing a published comparison's seed (``benchmarks/reproduce.py``): train one arm's seed
again with what the results file records, and say how the rerun and a fresh seed compare with
the published seeds; and whether two runs of one seed, made by two commits on one machine, are
the same run (``benchmarks/bit_for_bit.py``)."""

from __future__ import annotations

import math
from pathlib import Path

import torch

from ..training.evaluation import evaluate_checkpoint
from .harness import train_seed
from .results import machine

TOLERANCE = 0.01  # the largest difference in a success rate a same-machine rerun may show
TIMES = ("seconds", "collect_fps", "train_fps")  # wall-clock figures: differ between any two runs


def expectation(published: dict, threads: int) -> dict:
    """Whether this rerun runs where the results file was made (CPU model and thread count), and
    what it is therefore expected to show."""
    same = published.get("machine") == machine() and published.get("threads") == threads
    if same:
        expected = f"the published evaluation to within {TOLERANCE} (same machine and thread count)"
    else:
        expected = (
            "inside the published seeds' range: another CPU or thread count rounds differently, "
            "so the rerun is another draw from the seed spread"
        )
    return {"published_machine": published.get("machine"), "same_machine": same, "expected": expected}


def rerun_seed(published: dict, name: str, arm: str, seed: int, runs: str | Path) -> dict[str, dict[str, float]]:
    """Train ``seed`` of ``arm`` afresh into ``<runs>/<name>/<arm>/seed<seed>`` with the overrides,
    frames and world the file records, and evaluate it on the same unseen episodes."""
    overrides = [o for o in published["arms"][arm]["overrides"] if not o.startswith("log.")] + ["log.progress=false"]
    final, _ = train_seed(name, arm, overrides, seed, published["frames_per_run"], runs)
    world = published.get("judged_in")
    return evaluate_checkpoint(final, published["episodes"], published["eval_seed"], world=world)


def rerun_record(arm: dict, seed: int, again: dict) -> dict:
    """Per way of acting: the published and the rerun success of ``seed``, their difference,
    whether it is within :data:`TOLERANCE` and inside the published seeds' range."""
    out = {}
    published = {s["seed"]: s for s in arm["seeds"]}[seed]
    for actions, metrics in again.items():
        then, now = published["evaluation"][actions]["success_rate"], metrics["success_rate"]
        values = [s["evaluation"][actions]["success_rate"] for s in arm["seeds"]]
        out[actions] = {
            "published": then,
            "rerun": now,
            "difference": now - then,
            "within_tolerance": abs(now - then) <= TOLERANCE,
            "inside_published_range": min(values) <= now <= max(values),
        }
        print(f"seed {seed}, {actions}: published {then:.3f}, rerun {now:.3f} ({now - then:+.3f})")
    return out


def fresh_record(arm: dict, seed: int, fresh: dict) -> dict:
    """Per way of acting: where a seed the comparison never used lands, against the arm's
    t-interval for the mean and the range of its published seeds."""
    out = {}
    for actions, metrics in fresh.items():
        low, high = arm["summary"][actions]["success_rate"]["t_interval"]
        values = [s["evaluation"][actions]["success_rate"] for s in arm["seeds"]]
        value = metrics["success_rate"]
        out[actions] = {
            "success_rate": value,
            "t_interval": [low, high],
            "inside_t_interval": low <= value <= high,
            "published_range": [min(values), max(values)],
            "inside_published_range": min(values) <= value <= max(values),
        }
        print(
            f"fresh seed {seed}, {actions}: {value:.3f}; t-interval of the mean [{low:.3f}, {high:.3f}], "
            f"published seeds {min(values):.3f}-{max(values):.3f}"
        )
    return out


def same_history(a: list[dict], b: list[dict]) -> bool:
    """Every number both histories log, of every iteration, equal (nan equal to nan), wall-clock
    figures aside (a metric the later commit added is in one only: ``added``)."""
    if len(a) != len(b):
        return False

    def same(u, v) -> bool:
        return u == v or (isinstance(u, float) and isinstance(v, float) and math.isnan(u) and math.isnan(v))

    return all(same(x[k], y[k]) for x, y in zip(a, b, strict=True) for k in x.keys() & y.keys() if k not in TIMES)


def same_run(before: Path, after: Path) -> dict:
    """The two final checkpoints of one run: weights and history equal, how many tensors, what was added."""
    a, b = (torch.load(p / "checkpoints" / "final.pt", weights_only=False) for p in (before, after))
    tensors = [(a[n][k], b[n].get(k)) for n in ("actor", "critic") for k in a[n]]
    equal = a["actor"].keys() == b["actor"].keys() and a["critic"].keys() == b["critic"].keys()
    equal = equal and all(v is not None and torch.equal(u, v) for u, v in tensors)
    same = same_history(a["history"], b["history"])
    added = sorted(b["history"][0].keys() - a["history"][0].keys())
    return {"tensors": len(tensors), "weights_equal": bool(equal), "history_equal": same, "added": added}


def same_records(before: dict, after: dict) -> dict[str, dict[str, bool]]:
    """Golden records (``tests/golden.py``: team -> field -> tensor) made by two commits: per team
    and field, whether they are equal bit for bit (``False`` where one side lacks the field)."""
    return {
        team: {k: k in after.get(team, {}) and torch.equal(v, after[team][k]) for k, v in fields.items()}
        for team, fields in before.items()
    }
