"""Environment throughput: agent-steps per second under random actions, on this machine.

Each Mingle layout runs next to VMAS's own ``navigation`` scenario with the same number
of robots and environments, in one process, interleaved over several rounds so that
background load hits both alike; the best round of each is reported with the ratio.

    python benchmarks/throughput.py                 # 4 robots, 600 environments
    python benchmarks/throughput.py --num-envs 64 --rounds 2

Writes ``mingle/results/throughput.json`` (``--out``): the command, the commit, the machine
and, per world, the best agent-steps/s and its ratio to ``navigation``. Time it alone: another
job on the cores lowers every figure, the ratios less.
"""

from __future__ import annotations

import argparse

import torch

import mingle
from mingle.judging import command_line, provenance, results_folder, write_results
from mingle.judging.speed import agent_steps_per_second, vmas_env


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n-agents", type=int, default=4)
    parser.add_argument("--num-envs", type=int, default=600)
    parser.add_argument("--steps", type=int, default=50)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--layouts", nargs="*", default=None)
    parser.add_argument("--out", default=str(results_folder() / "throughput.json"), help="where the JSON goes")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    layouts = args.layouts or mingle.list_layouts()
    envs = {"navigation (VMAS)": vmas_env("navigation", args.n_agents, args.num_envs, args.device)}
    for name in layouts:
        envs[name] = vmas_env(mingle.MingleScenario(), args.n_agents, args.num_envs, args.device, layout=name)
    best = dict.fromkeys(envs, 0.0)
    for _ in range(args.rounds):
        for name, env in envs.items():
            best[name] = max(best[name], agent_steps_per_second(env, args.steps))

    base = best["navigation (VMAS)"]
    print(f"{args.n_agents} robots, {args.num_envs} environments, {args.device}, {args.threads} threads")
    print(f"{'world':<20} {'agent-steps/s':>14} {'x navigation':>13}")
    for name, rate in best.items():
        print(f"{name:<20} {rate:>14,.0f} {rate / base:>13.2f}")
    record = {
        **provenance(command_line("benchmarks/throughput.py")),
        "settings": {k: v for k, v in vars(args).items() if k != "out"},
        "worlds": [{"world": n, "agent_steps_per_s": r, "ratio": r / base} for n, r in best.items()],
    }
    print(f"wrote {write_results(args.out, record)}")


if __name__ == "__main__":
    main()
