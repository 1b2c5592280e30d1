"""How much of the return a centralised and a local critic explain on the same episodes.

For each seed of the ``team_corridor`` comparison (``mappo_vs_ippo.json``, MAPPO's final team)
and for the pilot candidates' MAPPO teams, one batch of episodes is played by sampling; a fresh
centralised critic (the global state) and a fresh local one (the robot's observation) are fitted
to the discounted return on half of the episodes and scored on the other half
(:func:`mingle.judging.critics.critic_information`). Writes
``mingle/results/critic_information.json``::

    python benchmarks/critic_information.py --episodes 200 --steps 1500 --threads 1
"""

from __future__ import annotations

import argparse
import statistics
from pathlib import Path

import torch

from mingle.judging import command_line, provenance, t_interval, write_results
from mingle.judging.critics import critic_information

ROOT = Path(__file__).resolve().parent / "checkpoints"
TEAMS = {  # world: its MAPPO teams' final checkpoints
    "team_corridor": [ROOT / f"mappo_vs_ippo/mappo/seed{s}/checkpoints/final.pt" for s in range(5)],
    **{
        c: [ROOT / f"pilots/ctde_pilot/{c}_mappo/seed{s}/checkpoints/final.pt" for s in (100, 101)]
        for c in ("blind", "doors_hidden")  # the two whose teams leave the floor (six: no success at all)
    },
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=200, help="episodes in the batch (half fit, half judge)")
    parser.add_argument("--steps", type=int, default=1500, help="Adam steps of each critic's fit")
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    if args.episodes < 4 or args.steps < 1:
        raise SystemExit(f"--episodes must be >= 4 and --steps >= 1, got {args.episodes}, {args.steps}")
    torch.set_num_threads(args.threads)
    out = {**provenance(command_line("benchmarks/critic_information.py")), "worlds": {}}
    for world, checkpoints in TEAMS.items():
        found = [c for c in checkpoints if c.is_file()]
        rows = [critic_information(c, args.episodes, args.steps) for c in found]
        for r, c in zip(rows, found, strict=True):
            r["checkpoint"] = str(c.relative_to(ROOT.parent.parent))
            print(
                f"{world} {c.parent.parent.name}: centralised {r['centralised']:.3f}, local {r['local']:.3f}",
                flush=True,
            )
        if rows:
            gaps = [r["gap"] for r in rows]
            summary = {k: statistics.fmean(r[k] for r in rows) for k in ("centralised", "local", "gap")}
            if len(gaps) > 1:
                ci = t_interval(gaps)
                summary["gap_interval"] = [ci.low, ci.high]
            out["worlds"][world] = {"teams": rows, "summary": summary}
    write_results("critic_information", out)
    print("wrote mingle/results/critic_information.json")


if __name__ == "__main__":
    main()
