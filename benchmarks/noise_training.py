"""Training with noisy LiDAR against training with clean LiDAR: chapter 9's 2 x 2 over seeds.

Two robots cross the ``pillars`` arena of chapter 9 (``mingle/configs/layouts/pillars.yaml``:
3 m x 3 m, six round pillars scattered afresh every episode) with the safety filter off, so
every pillar contact is the policy's own. The ``clean`` arm trains on exact scans, the
``noisy`` arm with Gaussian range noise (0.05 m) and one beam in five dropped (reading
3.5 m); everything else is equal. Each seed's
final policy is then judged twice on the same 500 unseen episodes (seeds from ``EVAL_SEED``, 10,000),
sensed clean and sensed noisy, with sampled actions and with the mode.

``mingle/results/noise_training.json`` holds, besides the usual per-seed evaluations and
intervals (``mingle.judging.run_comparison``, judged with clean sensing):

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
from pathlib import Path

from mingle.judging import ACTIONS, METRICS, cli, plot_sensing_grid
from mingle.judging.comparison import paired_differences
from mingle.judging.harness import judge_again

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
COST_METRICS = (*METRICS, "collisions_agent_obstacle")


def sensing_cost(records_clean: list[dict], records_noisy: list[dict]) -> dict:
    """Per way of acting and metric: the per-seed differences "sensed noisy minus sensed
    clean" of one arm, their mean and t-interval over seeds."""
    return paired_differences(records_clean, records_noisy, COST_METRICS)


def runs_folder() -> str:
    """The ``--runs`` folder of this command line (``runs`` by default)."""
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--runs", default="runs")
    return parser.parse_known_args()[0].runs


def judge(results: dict, plots: Path) -> None:
    """The same runs judged again with noisy sensing, what noise costs each arm, and the 2 x 2 plot."""
    noisy = judge_again("noise_training", ARMS, results, [*COMMON, *NOISY], runs_folder(), ("noisy", "clean"))
    results["sensed_noisy"] = noisy
    results["sensing_cost"] = {a: sensing_cost(results["arms"][a]["seeds"], noisy["arms"][a]["seeds"]) for a in ARMS}
    plot_sensing_grid(results, path=plots / "noise_training_grid.png")
    for actions in ACTIONS:
        print(f"sensed noisy, {actions}: {results['sensed_noisy']['comparison'][actions]['statement']}")
        for arm in ARMS:
            row = results["sensing_cost"][arm][actions]["success_rate"]
            print(f"  {arm}: success sensed noisy - clean {row['mean']:+.3f} {row['t_interval']}")


if __name__ == "__main__":
    about, pair = __doc__.splitlines()[0], ("noisy", "clean")
    cli("noise_training", ARMS, compare=pair, seeds=5, frames=600_000, description=about, judge_in=COMMON, finish=judge)
