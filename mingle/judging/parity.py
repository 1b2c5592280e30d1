"""Parity with the TorchRL multi-agent PPO tutorial (``benchmarks/parity_navigation.py``, which
holds the tutorial's loop itself): the kit's side of the comparison, the table, the plot and
the results record."""

from __future__ import annotations

import statistics
import tempfile
import time
from dataclasses import dataclass

from matplotlib.figure import Figure

from ..training import config, train
from .results import provenance


@dataclass
class Run:
    """One training: the reward curve (one value per iteration) and its cost."""

    name: str
    seed: int
    rewards: list[float]
    frames: int
    seconds: float  # the whole call
    loop_seconds: float  # the training loop alone (collection and updates)

    @property
    def final(self) -> float:
        return self.rewards[-1]

    @property
    def best(self) -> float:
        return max(self.rewards)

    def columns(self) -> tuple[float, float, float, float, float]:
        """Final reward, best reward, wall time, frames per second, loop time."""
        return self.final, self.best, self.seconds, self.frames / self.seconds, self.loop_seconds


def helpers(seed: int, iters: int, device: str, frames_per_batch: int) -> Run:
    """``mingle.train`` with the kit's ``tutorial`` experiment, ``iters`` iterations of ``frames_per_batch``."""
    with tempfile.TemporaryDirectory(prefix="mingle-parity-") as log_dir:
        cfg = config(
            [
                "+experiment=tutorial",
                f"seed={seed}",
                f"device={device}",
                f"train.frames={frames_per_batch * iters}",
                f"log.dir={log_dir}",
                "log.progress=false",
                "log.gif=false",
                "log.tensorboard=false",
            ]
        )
        start = time.perf_counter()
        result = train(cfg)
        seconds = time.perf_counter() - start
    rewards, last = [h["mean_episode_reward"] for h in result.history], result.history[-1]
    return Run("helpers", seed, rewards, last["frames"], seconds, last["seconds"])


def print_table(runs: list[Run]) -> None:
    """Per run (and, over several seeds, per side's mean): final and best reward, wall time (s),
    frames per second and the loop's time (s)."""

    def row(name: str, seed: object, final: float, best: float, seconds: float, fps: float, loop: float) -> None:
        print(f"{name:<10} {seed!s:>5} {final:>13.3f} {best:>8.3f} {seconds:>9.1f} {fps:>9.0f} {loop:>9.1f}")

    print(f"{'run':<10} {'seed':>5} {'final reward':>13} {'best':>8} {'wall (s)':>9} {'frames/s':>9} {'loop (s)':>9}")
    for r in runs:
        row(r.name, r.seed, *r.columns())
    if len({r.seed for r in runs}) > 1:
        for name in ("reference", "helpers"):
            columns = zip(*(r.columns() for r in runs if r.name == name), strict=True)
            row(name, "mean", *(statistics.mean(c) for c in columns))


def plot(runs: list[Run], path: str) -> None:
    """Both sides' reward per iteration, one line per run."""

    fig = Figure(figsize=(6, 4), dpi=100)
    ax = fig.add_subplot()
    colours = {"reference": "tab:gray", "helpers": "tab:blue"}
    for r in runs:
        label = f"{r.name} (seed {r.seed})"
        ax.plot(range(1, len(r.rewards) + 1), r.rewards, marker="o", color=colours[r.name], alpha=0.8, label=label)
    ax.set_xlabel("training iteration (6,000 frames)")
    ax.set_ylabel("mean episode reward")
    ax.set_title("VMAS navigation, 3 agents: TorchRL tutorial vs mingle helpers", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)


def report(runs: list[Run], settings: dict, command: str) -> dict:
    """Print the table, the difference of the final rewards (helpers - reference), the wall-time
    ratio and the parity verdict; the results record."""
    print()
    print_table(runs)
    ref = [r for r in runs if r.name == "reference"]
    mine = [r for r in runs if r.name == "helpers"]
    ref_final, mine_final = statistics.mean(r.final for r in ref), statistics.mean(r.final for r in mine)
    ratio = statistics.mean(r.seconds for r in mine) / statistics.mean(r.seconds for r in ref)
    several = len({r.seed for r in runs}) > 1
    mean = "mean " if several else ""
    print(f"\n{mean}final reward, helpers - reference: {mine_final - ref_final:+.3f}")
    if several:
        per_seed = ", ".join(f"seed {a.seed}: {b.final - a.final:+.3f}" for a, b in zip(ref, mine, strict=True))
        print(f"per seed: {per_seed}")
    print(f"wall time, helpers / reference: {ratio:.2f}")
    print("PARITY: helpers >= reference" if mine_final >= ref_final else "PARITY NOT REACHED")
    record = {
        **provenance(command),
        "settings": settings,
        "runs": [
            {
                "name": r.name,
                "seed": r.seed,
                "final": r.final,
                "best": max(r.rewards),
                "wall_s": r.seconds,
                "rewards": r.rewards,
            }
            for r in runs
        ],
        "difference": mine_final - ref_final,
        "wall_ratio": ratio,
    }
    return record
