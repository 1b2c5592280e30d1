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
import json
from pathlib import Path

import torch
from omegaconf import OmegaConf

import mingle
from mingle.training.sweeps import compact, read_run

RESULTS = Path(__file__).resolve().parents[1] / "mingle" / "results"  # read by mingle.benchmark_results
ORIGINAL = Path(__file__).resolve().parent / "checkpoints/teams/doors-4-original/seed0/stage2/checkpoints/final.pt"

HARDEST = [
    "env.layout=doors_clutter",
    "env.n_agents=6",
    "+env.n_obstacles=2",
    "env.lidar_noise_std=0.01",
    "algo.critic_input=pooled",
]
BATCH = ["env.num_envs=120", "train.frames_per_batch=54000", "train.minibatch_size=5400"]
ARMS = {
    "scratch": [*HARDEST, *BATCH],
    "curriculum": ["curriculum=default"],
    "warm": ["curriculum=from_doors4", f"train.init={ORIGINAL}", "train.init_critic=false"],
}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arms", nargs="+", default=list(ARMS), choices=list(ARMS))
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=10_200_000)
    parser.add_argument("--episodes", type=int, default=200)
    parser.add_argument("--eval-seed", type=int, default=10_000)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--runs", default="runs/bench-curriculum")
    parser.add_argument("--reuse", nargs="*", default=[], help="ARM=RUN_FOLDER: include a finished run")
    parser.add_argument("--checkpoint", nargs="*", default=[], help="LABEL=CHECKPOINT: evaluate a policy as it is")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results"))
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    folders: dict[str, list[Path]] = {arm: [] for arm in ARMS}
    for item in args.reuse:
        arm, _, path = item.partition("=")
        if arm not in ARMS or not path:
            raise ValueError(f"--reuse takes ARM=RUN_FOLDER with ARM in {list(ARMS)}, got {item!r}")
        folders[arm].append(Path(path))
    for seed in range(args.seeds):
        for arm in args.arms:
            overrides = [*ARMS[arm], f"seed={seed}", f"train.frames={args.frames}", "log.gif=false"]
            overrides += [f"log.dir={args.runs}", f"log.name={arm}-seed{seed}", "log.tensorboard=false"]
            folders[arm].append(mingle.train(mingle.config(overrides)).run_dir)

    hard = mingle.training.env_kwargs(mingle.config(HARDEST))
    env = mingle.make_env(num_envs=100, seed=args.eval_seed, **hard)

    def judge(checkpoint) -> dict:
        policy = mingle.load_policy(checkpoint, env=env)
        return {
            mode: mingle.evaluate(policy, env, args.episodes, seed=args.eval_seed, deterministic=mode == "mode")
            for mode in ("sampled", "mode")
        }

    results = {}
    for arm, paths in folders.items():
        for path in paths:
            run, checkpoint = read_run(path), path / "checkpoints" / "final.pt"
            data = mingle.load_checkpoint(checkpoint)
            results[path.name] = {
                "arm": arm,
                "frames_total": data.get("frames_total", run.history[-1]["frames"]),
                "frames_before": sum(r["frames"] for r in data.get("lineage", [])),  # runs it continued, on record
                "transitions": run.transitions,
                "evaluation": judge(checkpoint),
                "history": compact(run.history),
            }
    for item in args.checkpoint:
        label, _, checkpoint = item.partition("=")
        data = mingle.load_checkpoint(checkpoint)
        total = data.get("frames_total", data.get("frames", 0))
        results[label] = {"arm": "as is", "frames_total": total, "transitions": [], "evaluation": judge(checkpoint)}
    for name, r in results.items():
        ev = r["evaluation"]
        print(
            f"{r['arm']:<10} {name:<28} frames {r['frames_total']:>12,.0f}  success on the hardest stage: "
            f"sampled {ev['sampled']['success_rate']:.3f}, mode {ev['mode']['success_rate']:.3f}, "
            f"collision-free {ev['sampled']['collision_free_rate']:.3f}",
            flush=True,
        )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    RESULTS.mkdir(exist_ok=True)
    (RESULTS / "curriculum_doors.json").write_text(json.dumps({"hardest": hard, "runs": results}, indent=1))
    plot(results, out / "curriculum_doors.png")
    print(f"wrote {out / 'curriculum_doors.png'} and {RESULTS / 'curriculum_doors.json'}")
    print(f"hardest stage: {OmegaConf.create(hard)}")


def plot(results: dict, path: Path) -> None:
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 3.8), dpi=100)
    colours = iter(plt.cm.tab10.colors)
    for name, r in results.items():
        if not r.get("history"):
            continue
        colour, offset = next(colours), r.get("frames_before", 0)
        frames = [offset + h["frames"] for h in r["history"]]
        ax.plot(frames, [h["success_rate"] for h in r["history"]], color=colour, label=f"{r['arm']} ({name})")
        for t in r["transitions"][1:]:
            ax.axvline(offset + t["frames"], color=colour, ls=":", lw=1)
            ax.text(offset + t["frames"], 1.02, t["name"], rotation=90, va="bottom", ha="right", fontsize=7)
    ax.set_xlabel("frames (after the runs before the first on record)")
    ax.set_ylabel("success rate (stage being trained)")
    ax.set_ylim(0, 1.0)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


if __name__ == "__main__":
    main()
