"""The LiDAR safety filter on and off: contacts, collision-free episodes and time to goal.

Evaluation only, no training: the scripted ``go_to_goal`` team and the shipped ``doors-4``
team (its mode and its samples) on ``doors`` with 4 robots, each with ``safety_filter`` off
and on, on the same unseen episodes (seeds from ``--seed`` on). Prints a table with 95%
bootstrap intervals over episodes and writes it, with the command and versions, to
``--out`` (default ``mingle/results/safety_filter.json``, where ``mingle.judging.benchmark_results`` finds it).

    python benchmarks/safety_filter.py                          # 200 episodes per arm
    python benchmarks/safety_filter.py --episodes 100 --threads 1
"""

from __future__ import annotations

import argparse
import time

import torch
import torchrl
import vmas

from mingle.judging import EVAL_SEED, command_line, provenance, results_folder, write_results
from mingle.judging.safety import print_table, safety_row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=200, help="episodes per arm (same seeds for every arm)")
    parser.add_argument("--num-envs", type=int, default=100, help="environments per round (as train_doors.py)")
    parser.add_argument("--seed", type=int, default=EVAL_SEED, help="first evaluation seed (training never used it)")
    parser.add_argument("--margin", type=float, default=0.1, help="safety_margin (m)")
    parser.add_argument("--gain", type=float, default=2.0, help="safety_gain (1/s)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--out", default=str(results_folder() / "safety_filter.json"))
    args = parser.parse_args()
    if args.episodes < 2:
        parser.error("--episodes must be at least 2 (intervals need two values)")
    torch.set_num_threads(args.threads)

    rows = []
    start = time.perf_counter()
    for policy_name in ("go_to_goal", "doors-4 mode", "doors-4 sampled"):
        for filter_on in (False, True):
            rows.append(safety_row(policy_name, filter_on, args))
            r = rows[-1]
            print(f"{policy_name:<16} filter {'on ' if filter_on else 'off'}: {r['eval_seconds']:.1f} s", flush=True)
    total = time.perf_counter() - start

    print_table(rows, args)
    print(f"total {total:.0f} s with {args.threads} thread(s)")

    record = {
        **provenance(command_line("benchmarks/safety_filter.py")),
        "world": "doors, 4 robots (mingle.list_pretrained()['doors-4'])",
        "args": vars(args),
        "seconds": total,
        "versions": {
            "torch": torch.__version__,
            "torchrl": torchrl.__version__,
            "vmas": vmas.__version__,
        },
        "table": rows,
    }
    print(f"wrote {write_results(args.out, record)}")


if __name__ == "__main__":
    main()
