"""Reproduce a published comparison's seed, and try a fresh one against the published arm.

Trains seed ``--seed`` of one arm of a shipped comparison again, from nothing, with the
overrides, frames and evaluation the results file records, into ``<runs>/<name>/<arm>/seed<s>``
(a new folder: the published run is not reused), and evaluates it on the same unseen episodes.
On the machine (CPU model) and thread count that made the results file, the same seed must give
the same evaluation: the script reports the difference from the published one against a
tolerance of 0.01. On another CPU floating-point rounding differs (matrix products take other
code paths) and a training run amplifies it, so the rerun is another draw from the seed spread:
there it is expected inside the published seeds' range, and the file says which of the two
was checked (``same_machine``, ``expected``). Then it trains a seed the
comparison never used (``--fresh-seed``) and says where it lands: inside or outside the arm's
t-interval for the mean, and inside or outside the range of the published seeds (a single
seed scatters by the seed spread, which is wider than the interval of a five-seed mean).
Writes ``mingle/results/reproduce_<name>.json`` (``--tag T``: ``reproduce_<name>_<T>.json``,
e.g. a rerun on another CPU kept beside the same-machine one)::

    python benchmarks/reproduce.py mappo_vs_ippo mappo --seed 0 --fresh-seed 5 --runs runs/reproduce
"""

from __future__ import annotations

import argparse

import torch

from mingle.judging import benchmark_results, provenance, write_results
from mingle.judging.reproduce import TOLERANCE, expectation, fresh_record, rerun_record, rerun_seed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("name", help="a comparison in mingle/results, e.g. mappo_vs_ippo")
    parser.add_argument("arm", help="one of its arms, e.g. mappo")
    parser.add_argument("--seed", type=int, default=0, help="the published seed to train again")
    parser.add_argument("--fresh-seed", type=int, default=None, help="a seed the comparison did not use")
    parser.add_argument("--runs", default="runs/reproduce", help="where the new runs go")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--tag", default=None, help="write reproduce_<name>_<tag>.json instead")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    published = benchmark_results(args.name)
    if args.arm not in published["arms"]:
        parser.error(f"{args.name} has the arms {list(published['arms'])}, not {args.arm!r}")
    arm = published["arms"][args.arm]
    seeds = [s["seed"] for s in arm["seeds"]]
    if args.seed not in seeds:
        parser.error(f"--seed {args.seed} is not a published seed of {args.arm} ({sorted(seeds)})")
    if args.fresh_seed is not None and args.fresh_seed in seeds:
        parser.error(f"--fresh-seed {args.fresh_seed} is a published seed; pick one outside {sorted(seeds)}")
    command = f"python benchmarks/reproduce.py {args.name} {args.arm} --seed {args.seed}"
    command += f" --fresh-seed {args.fresh_seed}" if args.fresh_seed is not None else ""
    command += f" --runs {args.runs} --threads {args.threads}" + (f" --tag {args.tag}" if args.tag else "")
    head = provenance(command)
    out: dict = {"command": command, "commit": head["commit"], "published_commit": published["commit"]}
    out |= {"machine": head["machine"], "tolerance": TOLERANCE, "rerun": {"seed": args.seed, "actions": {}}}
    out.update(expectation(published, args.threads))
    again = rerun_seed(published, args.name, args.arm, args.seed, args.runs)
    out["rerun"]["actions"] = rerun_record(arm, args.seed, again)
    if args.fresh_seed is not None:
        fresh = rerun_seed(published, args.name, args.arm, args.fresh_seed, args.runs)
        out["fresh"] = {"seed": args.fresh_seed, "actions": fresh_record(arm, args.fresh_seed, fresh)}
    print(f"wrote {write_results(f'reproduce_{args.name}' + (f'_{args.tag}' if args.tag else ''), out)}")


if __name__ == "__main__":
    main()
