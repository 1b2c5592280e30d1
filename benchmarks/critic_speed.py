"""Update speed of the pooled (Deep Sets) critic against the state critic, side by side.

Both train MAPPO on the same world with the same team size: one batch is collected once,
then each critic's PPO update (GAE and ``epochs`` passes of minibatches, exactly the loop
``mingle.train`` runs) is timed on it, alternating between the two over several rounds in
one process so that background load hits both alike. Prints frames/s per round, the
median of each and their ratio, and writes ``mingle/results/critic_speed.json``.

    python benchmarks/critic_speed.py                        # doors, 4 robots, the default batch
    python benchmarks/critic_speed.py --rounds 5 env.n_agents=6 env.layout=doors_clutter
"""

from __future__ import annotations

import argparse
import statistics

import torch

import mingle
from mingle.judging import command_line, provenance, write_results
from mingle.judging.speed import critic_batch, update_fps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("overrides", nargs="*", help="config overrides for both critics")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2)
    args = parser.parse_args()
    if args.rounds < 1:
        raise SystemExit(f"--rounds must be >= 1, got {args.rounds}")
    torch.set_num_threads(args.threads)
    base = mingle.config(args.overrides)
    env, obs_norm, state_norm, batch = critic_batch(base)
    critics = {"state": [], "pooled": []}
    for r in range(args.rounds):
        for name in critics:
            cfg = mingle.config([*args.overrides, f"algo.critic_input={name}"])
            critics[name].append(update_fps(cfg, env, obs_norm, state_norm, batch))
            print(f"round {r}: {name:>6} critic update {critics[name][-1]:,.0f} frames/s", flush=True)
    median = {k: statistics.median(v) for k, v in critics.items()}
    ratio = median["pooled"] / median["state"]
    print(f"median update: state {median['state']:,.0f}, pooled {median['pooled']:,.0f} frames/s; ratio {ratio:.2f}")
    out = {
        **provenance(command_line("benchmarks/critic_speed.py")),
        "n_agents": int(base.env.n_agents),
        "layout": str(base.env.layout),
        "frames_per_batch": int(base.train.frames_per_batch),
        "rounds": args.rounds,
        "update_fps": critics,
        "median_update_fps": median,
        "pooled_over_state": ratio,
    }
    print(f"wrote {write_results('critic_speed', out, indent=2)}")


if __name__ == "__main__":
    main()
