"""Training with noisy LiDAR against training with clean LiDAR: chapter 9's 2 x 2 over seeds.

Two robots cross the ``pillars`` arena of chapter 9 (``mingle/configs/layouts/pillars.yaml``:
3 m x 3 m, six round pillars scattered afresh every episode) with the safety filter off, so
every pillar contact is the policy's own. The ``clean`` arm trains on exact scans, the
``noisy`` arm with Gaussian range noise (0.05 m) and one beam in five dropped (reading
3.5 m); everything else is equal. Each seed's
final policy is then judged twice on the same 500 unseen episodes (seeds from 10,000),
sensed clean and sensed noisy, with sampled actions and with the mode.

``mingle/results/noise_training.json`` holds, besides the usual per-seed evaluations and
intervals (``benchmarks/compare.py``, judged with clean sensing):

- ``sensed_noisy``: the same for noisy sensing, with the noisy-trained minus the clean-trained
  arm under noisy sensing (Welch's interval over seeds, and the difference the seeds can detect);
- ``sensing_cost``: for each arm and metric, the per-seed paired difference "sensed noisy
  minus sensed clean" (the same team on the same episodes) with a t-interval over seeds.

The 2 x 2 plot goes to ``benchmarks/results/noise_training_grid.png``.

    python benchmarks/noise_training.py                 # 5 seeds x 600k frames per arm
    python benchmarks/noise_training.py --eval-only     # judge the finished runs again
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from compare import ACTIONS, cli, compare_arms, run_comparison, summarize_arm

import mingle
from mingle.training.comparison import plot_sensing_grid

NOISY = ["env.lidar_noise_std=0.05", "env.lidar_dropout=0.2"]
COMMON = [
    "env.layout=pillars",
    "env.n_agents=2",
    "env.num_envs=50",
    "env.max_steps=200",
    "env.safety_filter=false",
    "train.frames_per_batch=10000",
    "train.minibatch_size=2500",
    "train.epochs=4",
]
ARMS = {"clean": COMMON, "noisy": [*COMMON, *NOISY]}
# Paired per seed: episode-level rates and the contact count the chapter reads.
COST_METRICS = ("success_rate", "collision_free_rate", "collisions_agent_obstacle")


def sensing_cost(records_clean: list[dict], records_noisy: list[dict]) -> dict:
    """Per way of acting and metric: the per-seed differences "sensed noisy minus sensed
    clean" of one arm, their mean and t-interval over seeds."""
    out: dict = {}
    for actions in ACTIONS:
        out[actions] = {}
        for metric in COST_METRICS:
            diffs = [
                n["evaluation"][actions][metric] - c["evaluation"][actions][metric]
                for c, n in zip(records_clean, records_noisy, strict=True)
            ]
            t = mingle.t_interval(diffs) if len(diffs) >= 2 else None
            out[actions][metric] = {
                "per_seed": diffs,
                "mean": statistics.fmean(diffs),
                "t_interval": [t.low, t.high] if t else None,
            }
    return out


def runs_folder() -> str:
    """The ``--runs`` folder of this command line (``runs`` by default)."""
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--runs", default="runs")
    return parser.parse_known_args()[0].runs


def judge_sensed_noisy(results: dict, plots: Path) -> None:
    """The same runs judged again with noisy sensing, what noise costs each arm, and the 2 x 2 plot."""
    seeds = [r["seed"] for r in results["arms"]["clean"]["seeds"]]
    with tempfile.TemporaryDirectory() as scratch:
        noisy = run_comparison(
            "noise_training",
            ARMS,
            seeds,
            results["frames_per_run"],
            episodes=results["episodes"],
            eval_seed=results["eval_seed"],
            compare=("noisy", "clean"),
            eval_only=True,
            runs=runs_folder(),
            results_dir=scratch,
            plots_dir=scratch,
            judge_in=[*COMMON, *NOISY],
        )
    results["sensed_noisy"] = {
        "judged_in": noisy["judged_in"],
        "arms": {
            a: {"seeds": d["seeds"], "summary": summarize_arm(d["seeds"], results["episodes"])}
            for a, d in noisy["arms"].items()
        },
        "comparison": compare_arms("noisy", noisy["arms"]["noisy"]["seeds"], "clean", noisy["arms"]["clean"]["seeds"]),
    }
    results["sensing_cost"] = {
        arm: sensing_cost(results["arms"][arm]["seeds"], noisy["arms"][arm]["seeds"]) for arm in ARMS
    }
    plot_sensing_grid(results, path=plots / "noise_training_grid.png")
    for actions in ACTIONS:
        print(f"sensed noisy, {actions}: {results['sensed_noisy']['comparison'][actions]['statement']}")
        for arm in ARMS:
            row = results["sensing_cost"][arm][actions]["success_rate"]
            print(f"  {arm}: success sensed noisy - clean {row['mean']:+.3f} {row['t_interval']}")


if __name__ == "__main__":
    cli(
        "noise_training",
        ARMS,
        compare=("noisy", "clean"),
        seeds=5,
        frames=600_000,
        description=__doc__.splitlines()[0],
        judge_in=COMMON,
        finish=judge_sensed_noisy,
    )
