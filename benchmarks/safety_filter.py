"""The LiDAR safety filter on and off: contacts, collision-free episodes and time to goal.

Evaluation only, no training: the scripted ``go_to_goal`` team and the shipped ``doors-4``
team (its mode and its samples) on ``doors`` with 4 robots, each with ``safety_filter`` off
and on, on the same unseen episodes (seeds from ``--seed`` on). Prints a table with 95%
bootstrap intervals over episodes and writes it, with the command and versions, to
``--out`` (default ``mingle/results/safety_filter.json``, where ``mingle.benchmark_results`` finds it).

    python benchmarks/safety_filter.py                          # 200 episodes per arm
    python benchmarks/safety_filter.py --episodes 100 --threads 1
"""

from __future__ import annotations

import argparse
import json
import math
import platform
import time
from pathlib import Path

import torch
import torchrl
import vmas
from compare import command_line

import mingle

CONTACTS = ("collisions_agent_agent", "collisions_agent_wall", "collisions_agent_obstacle")


def measure(policy_name: str, filter_on: bool, args: argparse.Namespace) -> dict:
    """One arm: a policy with the filter on or off, evaluated on ``args.episodes`` episodes."""
    kwargs = {**mingle.list_pretrained()["doors-4"], "safety_filter": filter_on}
    kwargs.update(safety_margin=args.margin, safety_gain=args.gain)
    env = mingle.make_env(num_envs=min(args.episodes, args.num_envs), seed=args.seed, **kwargs)
    if policy_name == "go_to_goal":
        policy, deterministic = mingle.go_to_goal(env), True
    else:
        policy, deterministic = mingle.load_policy("doors-4", env=env), policy_name.endswith("mode")
    start = time.perf_counter()
    per = mingle.evaluate_episodes(policy, env, n_episodes=args.episodes, seed=args.seed, deterministic=deterministic)
    seconds = time.perf_counter() - start
    contacts = sum(per[k] for k in CONTACTS)
    ttg = per["time_to_goal_s"]
    arrived = ttg[~ttg.isnan()]
    row = {
        "policy": policy_name,
        "safety_filter": filter_on,
        "episodes": args.episodes,
        "success_rate": per["success_rate"].mean().item(),
        "collision_free_rate": per["collision_free_rate"].mean().item(),
        "collision_free_ci95": list(mingle.bootstrap_ci(per["collision_free_rate"], seed=0)[1:]),
        "contacts_per_episode": contacts.mean().item(),
        "contacts_ci95": list(mingle.bootstrap_ci(contacts, seed=0)[1:]),
        **{f"{k}_per_episode": per[k].mean().item() for k in CONTACTS},
        "arrival_rate": per["arrival_rate"].mean().item(),
        # over the robots that arrived, as mingle.evaluate reports it: conditional on arriving
        "mean_time_to_goal_s": arrived.mean().item() if arrived.numel() else math.nan,
        "deadlock_rate": per["deadlock_rate"].mean().item(),
        "eval_seconds": seconds,
    }
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=200, help="episodes per arm (same seeds for every arm)")
    parser.add_argument("--num-envs", type=int, default=100, help="environments per round (as train_doors.py)")
    parser.add_argument("--seed", type=int, default=10_000, help="first evaluation seed (training never used it)")
    parser.add_argument("--margin", type=float, default=0.1, help="safety_margin (m)")
    parser.add_argument("--gain", type=float, default=2.0, help="safety_gain (1/s)")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument(
        "--out", default=str(Path(__file__).resolve().parents[1] / "mingle" / "results" / "safety_filter.json")
    )
    args = parser.parse_args()
    if args.episodes < 2:
        parser.error("--episodes must be at least 2 (intervals need two values)")
    torch.set_num_threads(args.threads)

    rows = []
    start = time.perf_counter()
    for policy_name in ("go_to_goal", "doors-4 mode", "doors-4 sampled"):
        for filter_on in (False, True):
            rows.append(measure(policy_name, filter_on, args))
            r = rows[-1]
            print(f"{policy_name:<16} filter {'on ' if filter_on else 'off'}: {r['eval_seconds']:.1f} s", flush=True)
    total = time.perf_counter() - start

    header = "| policy | filter | success | collision-free (95% CI) | contacts / episode (95% CI) | time to goal (s) |"
    print(
        f"\ndoors, 4 robots, {args.episodes} episodes per arm (seeds {args.seed}+), margin {args.margin} m, "
        f"gain {args.gain} 1/s"
    )
    print(header)
    print("| --- | --- | ---: | ---: | ---: | ---: |")
    for r in rows:
        cf, ct = r["collision_free_ci95"], r["contacts_ci95"]
        print(
            f"| {r['policy']} | {'on' if r['safety_filter'] else 'off'} | {r['success_rate']:.3f} "
            f"| {r['collision_free_rate']:.3f} [{cf[0]:.3f}, {cf[1]:.3f}] "
            f"| {r['contacts_per_episode']:.2f} [{ct[0]:.2f}, {ct[1]:.2f}] | {r['mean_time_to_goal_s']:.1f} |"
        )
    print(f"total {total:.0f} s with {args.threads} thread(s)")

    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    record = {
        "command": command_line("benchmarks/safety_filter.py"),
        "world": "doors, 4 robots (mingle.list_pretrained()['doors-4'])",
        "args": vars(args),
        "seconds": total,
        "versions": {
            "python": platform.python_version(),
            "torch": torch.__version__,
            "torchrl": torchrl.__version__,
            "vmas": vmas.__version__,
        },
        "table": rows,
    }
    out.write_text(json.dumps(record, indent=1))
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
