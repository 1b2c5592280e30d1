"""Command line: ``python -m mingle demo`` (more commands arrive with training).

    python -m mingle demo --layout doors --n-agents 4 --steps 300 --out runs/demo

builds a world, rolls out the scripted go-to-goal team in ``--num-envs`` environments,
writes a GIF of the first one and prints (and saves) the episode metrics.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
from pathlib import Path

import torch


def _write_json(path: Path, data: dict) -> None:
    """Write atomically: a half-written summary never replaces a good one."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        json.dump(data, f, indent=2)
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


def demo(args: argparse.Namespace) -> dict:
    from . import go_to_goal, make_env, render_rollout, summarize

    torch.manual_seed(args.seed)
    env = make_env(layout=args.layout, n_agents=args.n_agents, num_envs=args.num_envs, seed=args.seed)
    policy = None if args.policy == "random" else go_to_goal(env)
    out = Path(args.out)
    gif = out / f"{args.layout}-{args.policy}.gif"
    rollout = render_rollout(env, policy=policy, steps=args.steps, path=gif)
    metrics = summarize(rollout, dt=env.base_env._env.scenario.cfg.dt)
    summary = {"layout": args.layout, "n_agents": args.n_agents, "policy": args.policy, "seed": args.seed, **metrics}
    _write_json(out / "metrics.json", summary)
    width = max(len(k) for k in metrics)
    print(f"{args.policy} team on {args.layout!r}, {args.n_agents} robots, {metrics['episodes']:.0f} episodes")
    for key, value in metrics.items():
        print(f"  {key:<{width}}  {value:.3f}")
    print(f"GIF: {gif}\nmetrics: {out / 'metrics.json'}")
    return summary


def main(argv: list[str] | None = None) -> int:
    from . import list_layouts

    parser = argparse.ArgumentParser(prog="python -m mingle", description="The Mingle teaching kit.")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("demo", help="roll out a scripted team, write a GIF and a metrics summary")
    p.add_argument("--layout", default="doors", choices=list_layouts())
    p.add_argument("--n-agents", type=int, default=4)
    p.add_argument("--num-envs", type=int, default=32, help="episodes run side by side for the metrics")
    p.add_argument("--steps", type=int, default=None, help="episode length in steps of 0.1 s (default: the layout's)")
    p.add_argument("--policy", choices=["scripted", "random"], default="scripted")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/demo")
    args = parser.parse_args(argv)
    try:
        if args.command == "demo":
            demo(args)
    except ValueError as err:
        parser.error(str(err))
    return 0


if __name__ == "__main__":
    sys.exit(main())
