"""What each learning-per-frame setting of ``benchmarks/learning_per_frame.py`` costs in wall time,
measured side by side in one process so that background load hits every arm alike.

Each round collects one batch of the default's 60,000 frames (200 environments x 300 steps) with a
fresh actor, timing the collection, then times one PPO update of every arm on it (an arm with a
smaller batch updates on the first steps of every environment, as its collector would hand them
over), alternating the arms. A 3M-frame run then costs about ``3M / collect_fps + 3M / update_fps``
seconds: the projection printed per arm, with its ratio to the default's. The pilot's own wall
times were measured under uneven load (other runs and tests beside them); this is the fair one.
Writes ``mingle/results/update_cost.json``::

    python benchmarks/update_cost.py --rounds 3 --threads 2
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

import torch

import mingle
from mingle.judging import command_line, provenance, write_results
from mingle.judging.speed import timed_batch, update_fps

sys.path.insert(0, str(Path(__file__).resolve().parent))
from learning_per_frame import ARMS as ALL  # noqa: E402

ARMS = {a: o for a, o in ALL.items() if all(x.startswith("train.") for x in o)}  # same world: one batch serves all

FRAMES = 3_000_000


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--arms", nargs="+", choices=list(ARMS), default=list(ARMS))
    args = parser.parse_args()
    if args.rounds < 1:
        raise SystemExit(f"--rounds must be >= 1, got {args.rounds}")
    torch.set_num_threads(args.threads)
    collect, update, load = [], {a: [] for a in args.arms}, [os.getloadavg()[0]]
    for r in range(args.rounds):
        env, obs_norm, state_norm, batch, seconds = timed_batch(mingle.config([f"seed={r}"]))
        collect.append(batch.numel() / seconds)
        for arm in args.arms:
            cfg = mingle.config(ARMS[arm])
            steps = cfg.train.frames_per_batch // batch.shape[0]
            update[arm].append(update_fps(cfg, env, obs_norm, state_norm, batch[:, :steps]))
            print(f"round {r}: {arm:>22} update {update[arm][-1]:,.0f} frames/s", flush=True)
        print(f"round {r}: collection {collect[-1]:,.0f} frames/s", flush=True)
    load.append(os.getloadavg()[0])
    c = statistics.median(collect)
    projected = {a: FRAMES / c + FRAMES / statistics.median(v) for a, v in update.items()}
    base = projected.get("default", min(projected.values()))
    for arm, s in projected.items():
        print(f"{arm:>22}: 3M frames in about {s / 60:.1f} min ({s / base:.2f} x the default)")
    out = {
        **provenance(command_line("benchmarks/update_cost.py")),
        "threads": args.threads,
        "rounds": args.rounds,
        "collect_fps": collect,
        "update_fps": update,
        "projected_3M_s": projected,
        "over_default": {a: s / base for a, s in projected.items()},
        "load_average": {"start": load[0], "end": load[1]},  # 1-minute load: other work beside it
    }
    print(f"wrote {write_results('update_cost', out, indent=2)}")


if __name__ == "__main__":
    main()
