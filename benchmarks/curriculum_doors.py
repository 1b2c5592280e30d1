"""Curriculum against no curriculum on the hardest stage: success there, at the frames spent.

The hardest stage is the last of ``curriculum=default``: ``doors_clutter`` with 6 robots,
2 obstacles, LiDAR noise 0.01 m and a 45 s horizon. The arms, all MAPPO with the pooled
critic and 120 environments x 450 steps per batch:

* **scratch**: the hardest stage from the first frame;
* **curriculum**: ``curriculum=default``, from 2 robots up;
* **warm**: ``curriculum=from_doors4``, continuing ``doors-4-original`` (the team shipped as
  ``doors-4`` before the learning signal was fixed, kept as that recipe's seed 0).

``--reuse ARM=RUN_FOLDER`` adds a finished run instead of training one, and
``--checkpoint LABEL=CHECKPOINT`` (a file or a shipped name) adds a policy evaluated as it is.
Every policy is evaluated on ``--episodes`` episodes of the hardest stage with unseen seeds,
sampled and by its mode. Writes ``mingle/results/curriculum_doors.json`` and
``benchmarks/results/curriculum_doors.png`` (success against frames, stage changes marked).

    python benchmarks/curriculum_doors.py --arms scratch curriculum --seeds 3 --frames 7000000
    python benchmarks/curriculum_doors.py --seeds 0 --reuse warm=runs/curriculum-doors-6 \
        --checkpoint doors-4=benchmarks/checkpoints/teams/doors-4-original/seed0/stage2/checkpoints/final.pt
"""

from __future__ import annotations

import argparse
from functools import partial
from pathlib import Path

import torch
from omegaconf import OmegaConf

import mingle
from mingle.judging import EVAL_SEED, evaluate_checkpoint, results_folder, write_results
from mingle.judging.harness import checkpoint_record, pairs
from mingle.judging.plots import plot_stage_curves

ORIGINAL = Path(__file__).resolve().parent / "checkpoints/teams/doors-4-original/seed0/stage2/checkpoints/final.pt"
HARDEST = ["env.layout=doors_clutter", "env.n_agents=6", "+env.n_obstacles=2", "env.lidar_noise_std=0.01"]
HARDEST += ["algo.critic_input=pooled"]
BATCH = ["env.num_envs=120", "train.frames_per_batch=54000", "train.minibatch_size=5400"]
ARMS = {"scratch": [*HARDEST, *BATCH], "curriculum": ["curriculum=default"]}
ARMS["warm"] = ["curriculum=from_doors4", f"train.init={ORIGINAL}", "train.init_critic=false"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arms", nargs="+", default=list(ARMS), choices=list(ARMS))
    for flag, default in (("--seeds", 3), ("--frames", 10_200_000), ("--episodes", 200), ("--threads", 2)):
        parser.add_argument(flag, type=int, default=default)
    parser.add_argument("--eval-seed", type=int, default=EVAL_SEED)
    parser.add_argument("--runs", default="runs/bench-curriculum")
    parser.add_argument("--reuse", nargs="*", default=[], help="ARM=RUN_FOLDER: include a finished run")
    parser.add_argument("--checkpoint", nargs="*", default=[], help="LABEL=CHECKPOINT: evaluate a policy as it is")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results"))
    args = parser.parse_args()
    torch.set_num_threads(args.threads)
    folders: dict[str, list[Path]] = {arm: [] for arm in ARMS}
    for arm, path in pairs(args.reuse, "--reuse", ARMS):
        folders[arm].append(Path(path))
    for seed, arm in ((seed, arm) for seed in range(args.seeds) for arm in args.arms):
        overrides = [*ARMS[arm], f"seed={seed}", f"train.frames={args.frames}", "log.gif=false"]
        overrides += [f"log.dir={args.runs}", f"log.name={arm}-seed{seed}", "log.tensorboard=false"]
        folders[arm].append(mingle.train(mingle.config(overrides)).run_dir)
    hard = mingle.training.env_kwargs(mingle.config(HARDEST))
    judge = partial(evaluate_checkpoint, episodes=args.episodes, eval_seed=args.eval_seed, world=hard)
    runs = [(arm, path) for arm, paths in folders.items() for path in paths]
    results = {p.name: checkpoint_record(a, p / "checkpoints/final.pt", judge, p) for a, p in runs}
    results |= {label: checkpoint_record("as is", c, judge) for label, c in pairs(args.checkpoint, "--checkpoint")}
    for name, r in results.items():
        ev = r["evaluation"]
        print(f"{r['arm']:<10} {name:<28} frames {r['frames_total']:>12,.0f}  success on the hardest stage: ", end="")
        print(f"sampled {ev['sampled']['success_rate']:.3f}, mode {ev['mode']['success_rate']:.3f}", flush=True)
    plot_stage_curves(results, Path(args.out) / "curriculum_doors.png")
    print(f"wrote {write_results(results_folder() / 'curriculum_doors.json', {'hardest': hard, 'runs': results})}")
    print(f"hardest stage: {OmegaConf.create(hard)}")


if __name__ == "__main__":
    main()
