"""The LiDAR safety filter on and off (``benchmarks/safety_filter.py``): one row per policy and
filter setting of contacts, collision-free episodes and time to goal, with bootstrap intervals
over episodes, and the table of those rows."""

from __future__ import annotations

import argparse
import math
import time

from ..env import make_env
from ..policies import go_to_goal
from ..training import evaluate_episodes, list_pretrained, load_policy
from .stats import bootstrap_ci

CONTACTS = ("collisions_agent_agent", "collisions_agent_wall", "collisions_agent_obstacle")


def safety_row(policy_name: str, filter_on: bool, args: argparse.Namespace) -> dict:
    """One arm: a policy with the filter on or off, evaluated on ``args.episodes`` episodes."""
    kwargs = {**list_pretrained()["doors-4"], "safety_filter": filter_on}
    kwargs.update(safety_margin=args.margin, safety_gain=args.gain)
    env = make_env(num_envs=min(args.episodes, args.num_envs), seed=args.seed, **kwargs)
    if policy_name == "go_to_goal":
        policy, deterministic = go_to_goal(env), True
    else:
        policy, deterministic = load_policy("doors-4", env=env), policy_name.endswith("mode")
    start = time.perf_counter()
    per = evaluate_episodes(policy, env, n_episodes=args.episodes, seed=args.seed, deterministic=deterministic)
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
        "collision_free_ci95": list(bootstrap_ci(per["collision_free_rate"], seed=0)[1:]),
        "contacts_per_episode": contacts.mean().item(),
        "contacts_ci95": list(bootstrap_ci(contacts, seed=0)[1:]),
        **{f"{k}_per_episode": per[k].mean().item() for k in CONTACTS},
        "arrival_rate": per["arrival_rate"].mean().item(),
        # over the robots that arrived, as evaluate reports it: conditional on arriving
        "mean_time_to_goal_s": arrived.mean().item() if arrived.numel() else math.nan,
        "deadlock_rate": per["deadlock_rate"].mean().item(),
        "eval_seconds": seconds,
    }
    return row


def print_table(rows: list[dict], args: argparse.Namespace) -> None:
    """The rows as a Markdown table, after a line naming the world and the filter's settings."""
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
