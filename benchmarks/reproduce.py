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
import json
from pathlib import Path

import torch
from compare import RESULTS, evaluate_checkpoint, git_commit, machine, train_seed

import mingle

TOLERANCE = 0.01


def expectation(published: dict, threads: int) -> dict:
    """Whether this rerun runs where the results file was made (CPU model and thread count), and
    what it is therefore expected to show."""
    same = published.get("machine") == machine() and published.get("threads") == threads
    if same:
        expected = f"the published evaluation to within {TOLERANCE} (same machine and thread count)"
    else:
        expected = (
            "inside the published seeds' range: another CPU or thread count rounds differently, "
            "so the rerun is another draw from the seed spread"
        )
    return {"published_machine": published.get("machine"), "same_machine": same, "expected": expected}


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

    published = mingle.benchmark_results(args.name)
    if args.arm not in published["arms"]:
        parser.error(f"{args.name} has the arms {list(published['arms'])}, not {args.arm!r}")
    arm = published["arms"][args.arm]
    seeds = {s["seed"]: s for s in arm["seeds"]}
    if args.seed not in seeds:
        parser.error(f"--seed {args.seed} is not a published seed of {args.arm} ({sorted(seeds)})")
    if args.fresh_seed is not None and args.fresh_seed in seeds:
        parser.error(f"--fresh-seed {args.fresh_seed} is a published seed; pick one outside {sorted(seeds)}")
    overrides = [o for o in arm["overrides"] if not o.startswith("log.")] + ["log.progress=false"]
    frames, episodes, eval_seed = published["frames_per_run"], published["episodes"], published["eval_seed"]
    world = published.get("judged_in")

    def run(seed: int) -> dict:
        final, _ = train_seed(args.name, args.arm, overrides, seed, frames, args.runs)
        return evaluate_checkpoint(final, episodes, eval_seed, world=world)

    out: dict = {
        "command": "python benchmarks/reproduce.py "
        + f"{args.name} {args.arm} --seed {args.seed}"
        + (f" --fresh-seed {args.fresh_seed}" if args.fresh_seed is not None else "")
        + f" --runs {args.runs} --threads {args.threads}"
        + (f" --tag {args.tag}" if args.tag else ""),
        "commit": git_commit(),
        "published_commit": published["commit"],
        "machine": machine(),
        "tolerance": TOLERANCE,
        "rerun": {"seed": args.seed, "actions": {}},
    }
    out.update(expectation(published, args.threads))
    again = run(args.seed)
    for actions, metrics in again.items():
        then = seeds[args.seed]["evaluation"][actions]["success_rate"]
        now = metrics["success_rate"]
        values = [s["evaluation"][actions]["success_rate"] for s in arm["seeds"]]
        out["rerun"]["actions"][actions] = {
            "published": then,
            "rerun": now,
            "difference": now - then,
            "within_tolerance": abs(now - then) <= TOLERANCE,
            "inside_published_range": min(values) <= now <= max(values),
        }
        print(f"seed {args.seed}, {actions}: published {then:.3f}, rerun {now:.3f} ({now - then:+.3f})")
    if args.fresh_seed is not None:
        fresh = run(args.fresh_seed)
        out["fresh"] = {"seed": args.fresh_seed, "actions": {}}
        for actions, metrics in fresh.items():
            summary = arm["summary"][actions]["success_rate"]
            low, high = summary["t_interval"]
            values = [s["evaluation"][actions]["success_rate"] for s in arm["seeds"]]
            value = metrics["success_rate"]
            out["fresh"]["actions"][actions] = {
                "success_rate": value,
                "t_interval": [low, high],
                "inside_t_interval": low <= value <= high,
                "published_range": [min(values), max(values)],
                "inside_published_range": min(values) <= value <= max(values),
            }
            print(
                f"fresh seed {args.fresh_seed}, {actions}: {value:.3f}; t-interval of the mean "
                f"[{low:.3f}, {high:.3f}], "
                f"published seeds {min(values):.3f}-{max(values):.3f}"
            )
    path = Path(RESULTS) / f"reproduce_{args.name}{'_' + args.tag if args.tag else ''}.json"
    path.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
