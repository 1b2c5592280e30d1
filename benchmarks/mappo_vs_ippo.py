"""MAPPO against IPPO on ``intersection``: several seeds each, the same frame budget.

Both algorithms share everything (world, networks, PPO settings) except the critic:
MAPPO's sees the global state and the robot's own observation, IPPO's only the latter.
Writes a plot of success rate against frames (mean and min-max band over seeds), a
table, and the raw histories to ``--out`` (default ``benchmarks/results``).

    python benchmarks/mappo_vs_ippo.py                     # 3 seeds, 900k frames each
    python benchmarks/mappo_vs_ippo.py --seeds 1 --frames 120000   # a quick look
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
from pathlib import Path

import torch
from matplotlib.figure import Figure

import mingle

KEYS = ("success_rate", "arrival_rate", "collision_free_rate", "mean_episode_reward")


def run(algo: str, seed: int, frames: int, extra: list[str], log_dir: str) -> list[dict]:
    overrides = [f"algo={algo}", f"seed={seed}", "env.layout=intersection", f"train.frames={frames}"]
    overrides += [f"log.dir={log_dir}", "log.progress=false", "log.gif=false", "log.tensorboard=false", *extra]
    return mingle.train(mingle.config(overrides)).history


def band(histories: list[list[dict]], key: str) -> tuple[list[float], list[float], list[float], list[float]]:
    length = min(len(h) for h in histories)
    frames = [histories[0][i]["frames"] for i in range(length)]
    rows = [[h[i][key] for h in histories] for i in range(length)]
    return frames, [statistics.fmean(r) for r in rows], [min(r) for r in rows], [max(r) for r in rows]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=900_000)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", default="benchmarks/results")
    parser.add_argument("overrides", nargs="*", help="extra config overrides for both algorithms")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    results: dict[str, list[list[dict]]] = {"mappo": [], "ippo": []}
    with tempfile.TemporaryDirectory() as log_dir:
        for seed in range(args.seeds):
            for algo in results:
                history = run(algo, seed, args.frames, args.overrides, log_dir)
                results[algo].append(history)
                last = history[-1]
                print(f"{algo} seed {seed}: success {last['success_rate']:.3f} in {last['seconds']:.0f} s", flush=True)

    fig = Figure(figsize=(13, 3.4), dpi=110)
    for i, key in enumerate(("success_rate", "arrival_rate", "collision_free_rate")):
        ax = fig.add_subplot(1, 3, i + 1)
        for algo, colour in (("mappo", "tab:blue"), ("ippo", "tab:orange")):
            frames, mean, low, high = band(results[algo], key)
            ax.plot(frames, mean, color=colour, label=algo.upper())
            ax.fill_between(frames, low, high, color=colour, alpha=0.2)
        ax.set_xlabel("frames")
        ax.set_title(f"{key.replace('_', ' ')} ({args.seeds} seeds, min-max)", fontsize=10)
        ax.grid(alpha=0.3)
        ax.legend()
    fig.tight_layout()
    fig.savefig(out / "mappo_vs_ippo.png")

    print(f"\nintersection, 4 robots, {args.frames:,} frames per run, {args.seeds} seeds")
    print(f"{'algo':<6}" + "".join(f"{k:>26}" for k in KEYS) + f"{'wall s':>9}")
    table = {}
    for algo, histories in results.items():
        finals = {k: [h[-1][k] for h in histories] for k in KEYS}
        table[algo] = {k: (statistics.fmean(v), statistics.pstdev(v)) for k, v in finals.items()}
        wall = statistics.fmean(h[-1]["seconds"] for h in histories)
        cells = "".join(f"{m:>18.3f} ± {s:<5.3f}" for m, s in table[algo].values())
        print(f"{algo:<6}{cells}{wall:>9.0f}")
    (out / "mappo_vs_ippo.json").write_text(json.dumps({"frames": args.frames, "table": table, "runs": results}))


if __name__ == "__main__":
    main()
