"""Shaped against sparse reward on ``corridor``: frames (and seconds) to reach 0.8 success.

* **sparse**: the goal bonus and the contact penalties only (``progress``, ``distance`` and ``time`` off).
* **shaped**: the default reward, which adds potential-based ``progress``, the ``distance`` cost and ``time``.

Everything else is shared: 2 robots, MAPPO, 100 environments, 30k-frame batches. Writes
``mingle/results/shaping_corridor.json`` (per-run curves and times to target) and ``.png`` (success
against frames, mean and min-max band over seeds) to ``--out``, and prints the table.

    python benchmarks/shaping_corridor.py                      # 3 seeds, 600k frames per run
    python benchmarks/shaping_corridor.py --seeds 1 --frames 300000   # a quick look
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
from pathlib import Path

import torch

import mingle
from mingle.training.sweeps import aggregate, compact, find_runs, frames_to_reach, plot_aggregate

RESULTS = Path(__file__).resolve().parents[1] / "mingle" / "results"  # read by mingle.benchmark_results

ARMS = {
    "sparse": ["+env.reward={progress: 0.0, distance: 0.0, time: 0.0}"],
    "shaped": [],
}
COMMON = [
    "env.layout=corridor",
    "env.n_agents=2",
    "env.num_envs=100",
    "train.frames_per_batch=30000",
    "train.minibatch_size=3000",
    "train.lr=3e-4",  # the step size and entropy bonus the published runs used
    "train.entropy_coeff=1e-2",
    "log.gif=false",
    "log.tensorboard=false",
    "log.progress=false",
]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=600_000)
    parser.add_argument("--target", type=float, default=0.8)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--runs", default="runs/bench-shaping", help="where the run folders go")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results"))
    parser.add_argument("--plot-only", action="store_true", help="re-read --runs instead of training")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    if not args.plot_only:
        for seed in range(args.seeds):
            for arm, extra in ARMS.items():
                overrides = [*COMMON, *extra, f"seed={seed}", f"train.frames={args.frames}"]
                overrides += [f"log.dir={args.runs}", f"log.name={arm}-seed{seed}", f"+arm={arm}"]  # +arm: the group
                result = mingle.train(mingle.config(overrides))
                print(f"{arm} seed {seed}: final success {result.history[-1]['success_rate']:.2f}", flush=True)

    runs = find_runs(args.runs)
    table = {}
    for arm in ARMS:
        members = [r for r in runs if r.config.get("arm") == arm]
        reach = [frames_to_reach(r, "success_rate", args.target) for r in members]
        finals = [r.history[-1]["success_rate"] for r in members]
        hit = [f for f, _ in reach if not math.isnan(f)]
        table[arm] = {
            "runs": [r.path.name for r in members],
            "frames_to_target": [f for f, _ in reach],
            "seconds_to_target": [s for _, s in reach],
            "reached": f"{len(hit)}/{len(members)}",
            "mean_frames_to_target": statistics.fmean(hit) if hit else math.nan,
            "final_success": finals,
        }
    print(f"\nframes to success >= {args.target} (budget {args.frames:,} per run):")
    for arm, row in table.items():
        frames = ", ".join("-" if math.isnan(f) else f"{f / 1e6:.2f}M" for f in row["frames_to_target"])
        finals = ", ".join(f"{x:.2f}" for x in row["final_success"])
        print(f"  {arm:<7} reached {row['reached']}: {frames}   final success {finals}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    curves = aggregate(runs, by="arm", metric="success_rate")
    ax = plot_aggregate(curves, "success_rate", band="range")
    ax.axhline(args.target, color="grey", ls=":", lw=1)
    ax.set_title(f"corridor, 2 robots: sparse vs shaped reward ({args.seeds} seeds)")
    ax.figure.tight_layout()
    ax.figure.savefig(out / "shaping_corridor.png")
    histories = {r.path.name: {"arm": r.config.arm, "history": compact(r.history)} for r in runs}
    card = {"target": args.target, "frames": args.frames, "table": table, "runs": histories}
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "shaping_corridor.json").write_text(json.dumps(card, indent=1))
    print(f"wrote {out / 'shaping_corridor.png'} and {RESULTS / 'shaping_corridor.json'}")


if __name__ == "__main__":
    main()
