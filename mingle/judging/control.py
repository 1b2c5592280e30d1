"""The fair control for the shipped curriculum (``benchmarks/doors4_control.py``): a
``doors-4-original`` team trained on the hardest stage directly, against the same team taken
there through the curriculum (the first steps of the ``curriculum-doors-6`` recipe, up to
``LAST``), for the same frames; one recipe seed per arm."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import torch

from ..training import config, env_kwargs, load_checkpoint
from ..training.evaluation import ACTIONS, EVAL_SEED, evaluate_checkpoint
from . import harness
from .comparison import compare_arms, summarize_arm
from .harness import print_summary, train_run
from .plots import plot_comparison
from .results import results_header, write_results
from .sweeps import read_run
from .teams import EARLIER, HARDEST, RECIPES, final_of, seed_dir
from .teams import train as train_recipe

NAME = "doors4_control"
TEAM = "curriculum-doors-6"
START = "doors-4-original"  # the team the curriculum recipe starts from
LAST = "cd6-c"  # the recipe's last step before the hardest stage
ARMS = ("curriculum", "direct")


def curriculum_frames() -> int:
    """The frames the recipe's steps up to ``LAST`` ask for (``train.frames`` of each step)."""
    total = 0
    for step, template in RECIPES[TEAM]:
        total += int(next(o.split("=", 1)[1] for o in template if o.startswith("train.frames=")))
        if step == LAST:
            return total
    raise AssertionError(f"{LAST} is not a step of {TEAM}")


def direct_folder(runs: Path, seed: int) -> Path:
    """The direct arm's run folder for ``seed``."""
    return runs / NAME / "direct" / f"seed{seed}"


def direct_overrides(runs: Path, teams: Path, seed: int, frames: int) -> list[str]:
    """The direct arm: the seed's ``doors-4-original`` final policy on the hardest stage for ``frames``."""
    folder = direct_folder(runs, seed)
    return [
        *EARLIER,
        *HARDEST,
        f"train.init={final_of(teams, START, seed)}",
        "train.init_critic=false",
        f"train.frames={frames}",
        f"seed={seed}",
        f"log.dir={folder.parent}",
        f"log.name={folder.name}",
        "log.gif=false",
    ]


def train_direct(runs: Path, teams: Path, seed: int, frames: int) -> Path:
    """Train the direct arm unless its run has finished (resuming an interrupted one); its final checkpoint."""
    folder = direct_folder(runs, seed)
    trained = train_run(folder, direct_overrides(runs, teams, seed, frames))
    print(f"direct seed {seed}: {'trained' if trained else 'finished run reused'}", flush=True)
    return folder / "checkpoints" / "final.pt"


def record(final: Path, seed: int, episodes: int, eval_seed: int, world: dict, before: dict) -> dict:
    """One arm's entry in the results format: frames and wall time of the arm itself (its
    checkpoint's totals less those of ``before``, the ``doors-4-original`` team both arms start from)."""
    saved = load_checkpoint(final)
    evaluation = evaluate_checkpoint(final, episodes, eval_seed, world=world)
    rates = ", ".join(f"{a} {evaluation[a]['success_rate']:.3f}" for a in ACTIONS)
    print(f"{final}: success {rates} on {episodes} episodes of the hardest stage", flush=True)
    return {
        "seed": seed,
        "frames": int(saved["frames_total"] - before["frames_total"]),
        "wall_s": float(saved["seconds_total"] - before["seconds_total"]),
        "evaluation": evaluation,
    }


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1, help="the recipe seed (its doors-4-original team must exist)")
    parser.add_argument("--arms", nargs="+", choices=ARMS, default=list(ARMS), help="the arms to train")
    parser.add_argument("--no-judge", action="store_true", help="train only; write no results")
    parser.add_argument("--judge-only", action="store_true", help="judge the finished runs; train nothing")
    parser.add_argument("--episodes", type=int, default=500)
    parser.add_argument("--eval-seed", type=int, default=EVAL_SEED)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--runs", type=Path, default=Path("benchmarks/checkpoints"))
    parser.add_argument(
        "--conditions",
        default="conditions not stated",
        help="what else ran while the arms trained, recorded with the results (wall times are timings only alone)",
    )
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    teams = args.runs / "teams"
    frames = curriculum_frames()
    if "curriculum" in args.arms and not args.judge_only:
        train_recipe(TEAM, args.seed, teams, until=LAST)
    if "direct" in args.arms and not args.judge_only:
        train_direct(args.runs, teams, args.seed, frames)
    if args.no_judge:
        return

    world = env_kwargs(config([*EARLIER, *HARDEST]))  # the signal both arms trained under
    finals = {
        "curriculum": seed_dir(teams, TEAM, args.seed) / LAST / "checkpoints" / "final.pt",
        "direct": direct_folder(args.runs, args.seed) / "checkpoints" / "final.pt",
    }
    missing = [str(f) for f in finals.values() if not f.is_file()]
    if missing:
        raise ValueError(f"no finished run for {missing}: train them first (without --no-judge)")
    start = load_checkpoint(final_of(teams, START, args.seed))
    results = results_header(
        # what reproduces the file from nothing: train whatever is missing, then judge
        f"python benchmarks/doors4_control.py --seed {args.seed} --episodes {args.episodes} --threads 1",
        frames,
        args.episodes,
        args.eval_seed,
        judged_in=world,
        start={"team": START, "seed": args.seed, "frames": int(start["frames_total"])},
        conditions=args.conditions,
    )
    for arm, final in finals.items():
        entry = record(final, args.seed, args.episodes, args.eval_seed, world, start)
        if arm == "curriculum":  # the stages of the last step, in its own frames
            entry["stages"] = [
                {"name": t["name"], "frames": t["frames"]} for t in read_run(final.parents[1]).transitions
            ]
        results["arms"][arm] = {"seeds": [entry], "summary": summarize_arm([entry], args.episodes)}
    results["comparison"] = compare_arms(
        "curriculum", results["arms"]["curriculum"]["seeds"], "direct", results["arms"]["direct"]["seeds"]
    )
    out = write_results(harness.RESULTS / f"{NAME}.json", results)
    results = json.loads(out.read_text())  # as the file holds it: nan as None
    plot_comparison(results, harness.PLOTS / f"{NAME}.png")
    print_summary(results)
    print(f"wrote {out} and {harness.PLOTS / f'{NAME}.png'}")
