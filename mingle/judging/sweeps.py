"""Many runs at once: read run folders, group them, and plot mean and spread.

A sweep (``python -m mingle train --multirun seed=0,1,2 algo=mappo,ippo``) writes one run
folder per job; :func:`aggregate` reads them back, groups them by a config key (say
``algo.name``) and puts each group's learning curves on a common frame grid, and
:func:`mingle.judging.plot_aggregate` draws the mean with a band of one standard deviation, or of the
min-max range. ``python -m mingle aggregate FOLDER...`` does both from the command line.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from omegaconf import DictConfig, OmegaConf


@dataclass
class Run:
    """One run folder: its resolved config, its ``progress.csv`` rows and stage changes."""

    path: Path
    config: DictConfig
    history: list[dict[str, float]]
    transitions: list[dict] = field(default_factory=list)

    def series(self, metric: str, x: str = "frames") -> tuple[np.ndarray, np.ndarray]:
        """``(x, metric)`` arrays over the run's iterations (nan where not logged)."""
        if self.history and metric not in self.history[0]:
            raise ValueError(f"{self.path}: no metric {metric!r}; logged: {sorted(self.history[0])}")
        xs = np.array([r[x] for r in self.history], dtype=float)
        ys = np.array([r.get(metric, math.nan) for r in self.history], dtype=float)
        return xs, ys


def _number(value: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


def read_run(path: str | Path) -> Run:
    """A run folder written by :func:`mingle.train`."""
    path = Path(path)
    if not (path / "progress.csv").is_file() or not (path / "config.yaml").is_file():
        raise ValueError(f"{path} is not a run folder (it needs progress.csv and config.yaml)")
    with open(path / "progress.csv", newline="") as f:
        history = [{k: _number(v) for k, v in row.items()} for row in csv.DictReader(f)]
    transitions = []
    if (path / "curriculum.csv").is_file():
        with open(path / "curriculum.csv", newline="") as f:
            transitions = [
                {**row, "stage": int(row["stage"]), "frames": int(row["frames"])} for row in csv.DictReader(f)
            ]
    return Run(path, OmegaConf.load(path / "config.yaml"), history, transitions)


def find_runs(*roots: str | Path) -> list[Run]:
    """Every run folder in or under ``roots`` (a sweep folder, or run folders themselves)."""
    found = sorted({p.parent for root in roots for p in Path(root).rglob("progress.csv")})
    if not found:
        raise ValueError(f"no run folders (with a progress.csv) under {[str(r) for r in roots]}")
    return [read_run(p) for p in found]


@dataclass
class Curve:
    """A group's curves on a common grid: ``mean``, ``std``, ``low``, ``high`` over runs."""

    label: str
    x: np.ndarray
    runs: np.ndarray  # [n_runs, len(x)]
    names: list[str]

    @property
    def mean(self) -> np.ndarray:
        return np.nanmean(self.runs, 0)

    @property
    def std(self) -> np.ndarray:
        return np.nanstd(self.runs, 0)

    @property
    def low(self) -> np.ndarray:
        return np.nanmin(self.runs, 0)

    @property
    def high(self) -> np.ndarray:
        return np.nanmax(self.runs, 0)


def aggregate(runs: list[Run], by: str = "algo.name", metric: str = "success_rate", points: int = 50) -> list[Curve]:
    """Group ``runs`` by the config key ``by`` and resample ``metric`` onto ``points`` frame
    counts shared by the group (up to the shortest run, so every point averages every run)."""
    if points < 2:
        raise ValueError(f"points must be >= 2, got {points}")
    groups: dict[str, list[Run]] = {}
    for run in runs:
        groups.setdefault(str(OmegaConf.select(run.config, by, default="?")), []).append(run)
    curves = []
    for label, members in sorted(groups.items()):
        series = [r.series(metric) for r in members]
        end = min(x[-1] for x, _ in series)
        grid = np.linspace(min(x[0] for x, _ in series), end, points)
        values = np.stack([np.interp(grid, x, y) for x, y in series])
        curves.append(Curve(label, grid, values, [r.path.name for r in members]))
    return curves


def frames_to_reach(run: Run, metric: str, target: float) -> tuple[float, float]:
    """Frames and seconds at the first iteration where ``metric`` >= ``target`` (nan if never)."""
    for row in run.history:
        if row.get(metric, -math.inf) >= target:
            return row["frames"], row["seconds"]
    return math.nan, math.nan


CURVE_KEYS = (
    "frames",
    "seconds",
    "success_rate",
    "arrival_rate",
    "collision_free_rate",
    "mean_episode_reward",
    "stage",
)


def compact(history: list[dict]) -> list[dict]:
    """The learning-curve columns of a history, rounded: what a results file keeps."""
    return [{k: round(float(r[k]), 4) for k in CURVE_KEYS if k in r} for r in history]
