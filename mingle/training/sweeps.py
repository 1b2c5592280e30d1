"""Many runs at once: read run folders, group them, and plot mean and spread.

A sweep (``python -m mingle train --multirun seed=0,1,2 algo=mappo,ippo``) writes one run
folder per job; :func:`aggregate` reads them back, groups them by a config key (say
``algo.name``) and puts each group's learning curves on a common frame grid, and
:func:`plot_aggregate` draws the mean with a band of one standard deviation, or of the
min-max range. ``python -m mingle aggregate FOLDER...`` does both from the command line.
"""

from __future__ import annotations

import csv
import json
import math
from dataclasses import dataclass, field
from importlib import resources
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


def plot_aggregate(curves: list[Curve], metric: str, path: str | Path | None = None, band: str = "std", ax=None):
    """Mean curve and a band (``"std"``: one standard deviation, ``"range"``: min to max) per group."""
    import matplotlib.pyplot as plt

    if band not in ("std", "range"):
        raise ValueError(f"band must be 'std' or 'range', got {band!r}")
    own = ax is None
    if own:
        fig, ax = plt.subplots(figsize=(6, 3.6), dpi=100)
    for c in curves:
        lo, hi = (c.mean - c.std, c.mean + c.std) if band == "std" else (c.low, c.high)
        line = ax.plot(c.x, c.mean, label=f"{c.label} (n={len(c.names)})")[0]
        ax.fill_between(c.x, lo, hi, color=line.get_color(), alpha=0.2)
    ax.set_xlabel("frames")
    ax.set_ylabel(metric.replace("_", " "))
    ax.grid(alpha=0.3)
    ax.legend()
    if own:
        fig.tight_layout()
        if path is not None:
            Path(path).parent.mkdir(parents=True, exist_ok=True)
            fig.savefig(path)
            plt.close(fig)
    return ax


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


def results_folder() -> Path:
    """Where the kit's measured results live (``mingle/results``, shipped with the package)."""
    return Path(str(resources.files("mingle").joinpath("results")))


def benchmark_results(name: str) -> dict:
    """Measured results shipped with the kit (``mingle/results/<name>.json``), written by
    the scripts in ``benchmarks/``: e.g. ``"shaping_corridor"``, ``"curriculum_doors"``."""
    folder = results_folder()
    path = folder / f"{name}.json"
    if not path.is_file():
        names = sorted(p.stem for p in folder.glob("*.json"))
        raise ValueError(f"no results called {name!r}; shipped: {names}")
    return json.loads(path.read_text())


def quote(spec: str) -> str:
    """One measured number from a shipped results file, formatted for prose:
    ``"<name>:<dotted.path>[:<format>]"``, where ``<name>`` is a file of ``mingle/results`` or
    ``pretrained/<team>``, a shipped team's evaluation card. The path walks the JSON (list items
    by index); ``path/60`` divides by 60 (seconds to minutes). The format is Python's (``".3f"``
    by default for a float, ``"+.3f"``, ``".0%"``, ``",d"``). A two-number list (an interval)
    comes out as ``"[low, high]"`` in that format, and a string (e.g. ``"1/3"``) as it is. The
    book's ``{result}`` role and the README's generated tables read numbers this way, so prose
    never holds a number typed by hand.

    >>> quote("mappo_vs_ippo:episodes:d")
    '500'
    """
    parts = spec.split(":")
    if len(parts) not in (2, 3) or not all(parts[:2]):
        raise ValueError(f"a quote is '<results name>:<dotted.path>[:<format>]', got {spec!r}")
    name, path = parts[0], parts[1]
    path, _, divisor = path.partition("/")  # "seconds/60": minutes
    card = name.startswith("pretrained/")
    value: object = _card(name.removeprefix("pretrained/")) if card else benchmark_results(name)
    for step in path.split("."):
        if isinstance(value, list) and step.lstrip("-").isdigit() and -len(value) <= int(step) < len(value):
            value = value[int(step)]
        elif isinstance(value, dict) and step in value:
            value = value[step]
        else:
            raise ValueError(f"{spec!r}: no {step!r} at this point of {name}.json (path {path!r})")
    if divisor:
        try:
            value = value / float(divisor)
        except (TypeError, ValueError):
            raise ValueError(f"{spec!r}: cannot divide {value!r} by {divisor!r}") from None
    fmt = parts[2] if len(parts) == 3 else None
    return _format(value, fmt, spec)


def _card(team: str) -> dict:
    path = Path(str(resources.files("mingle").joinpath("pretrained", f"{team}.json")))
    if not path.is_file():
        raise ValueError(f"no shipped team called {team!r} (mingle/pretrained/{team}.json)")
    return json.loads(path.read_text())


def _format(value: object, fmt: str | None, spec: str) -> str:
    if isinstance(value, str) and fmt is None:  # a count already written as text, e.g. "1/3"
        return value
    if isinstance(value, list) and len(value) == 2 and all(isinstance(v, (int, float)) for v in value):
        return f"[{_format(value[0], fmt, spec)}, {_format(value[1], fmt, spec)}]"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        shown = repr(value) if len(repr(value)) <= 60 else f"{type(value).__name__} {repr(value)[:50]}..."
        raise ValueError(f"{spec!r} is {shown}, not a number or an interval")
    if fmt is None:
        fmt = "d" if isinstance(value, int) else ".3f"
    try:
        return format(value, fmt).replace("-", "−")
    except ValueError as exc:
        raise ValueError(f"{spec!r}: format {fmt!r} does not apply to {value!r} ({exc})") from None
