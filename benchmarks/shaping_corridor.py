"""Shaped against sparse reward on ``corridor``, and the potential-based term on its own.

* **shaped**: the default reward: potential-based ``progress``, the ``distance`` cost and
  ``time`` on top of the goal bonus and the contact penalties.
* **sparse**: the goal bonus and the contact penalties only (``progress``, ``distance`` and
  ``time`` set to 0): a robot learns that it did well only when it arrives.
* **potential**: the sparse reward plus ``progress`` alone, the part of the shaping that the
  shaping theorem covers (it leaves every policy's ranking unchanged, chapter 6).

Everything else is shared and left at the kit's defaults: 2 robots, MAPPO, 100 environments
x 300 steps per batch, the time limit as truncation with a bootstrapped value. Each seed's
final policy is judged on 500 episodes with seeds from 10,000, sampled and by the mode
(``mingle.judging.run_comparison``); ``mingle/results/shaping_corridor.json`` gets the per-seed values,
each arm's mean with its t-interval, shaped minus sparse with Welch's interval and the
difference the seeds can detect, the same for potential minus shaped (``"potential_comparison"``:
what ``distance`` and ``time`` add to ``progress``), and each run's training curve; the plot goes to
``benchmarks/results/shaping_corridor.png``. A run takes a few minutes on 2 CPU cores.

    python benchmarks/shaping_corridor.py --threads 1 --runs benchmarks/checkpoints   # 5 seeds x 600k frames
    python benchmarks/shaping_corridor.py --seeds 2 --frames 120000 --episodes 200    # a quick look
"""

from __future__ import annotations

from pathlib import Path

from mingle.judging import ACTIONS, cli, compare_arms

COMMON = [
    "env.layout=corridor",
    "env.n_agents=2",
    "env.num_envs=100",
    "train.frames_per_batch=30000",
    "train.minibatch_size=3000",
    "log.gif=false",
    "log.tensorboard=false",
    "log.progress=false",
]
ARMS = {
    "shaped": COMMON,
    "sparse": [*COMMON, "+env.reward={progress: 0.0, distance: 0.0, time: 0.0}"],
    "potential": [*COMMON, "+env.reward={distance: 0.0, time: 0.0}"],
}


def potential_comparison(results: dict, plots: Path) -> None:
    """Potential minus shaped: what ``distance`` and ``time`` add to ``progress``."""
    if {"potential", "shaped"} <= set(results["arms"]):
        potential, shaped = results["arms"]["potential"]["seeds"], results["arms"]["shaped"]["seeds"]
        results["potential_comparison"] = compare_arms("potential", potential, "shaped", shaped)
        for actions in ACTIONS:
            print(f"{actions}: {results['potential_comparison'][actions]['statement']}")


if __name__ == "__main__":
    cli(
        "shaping_corridor",
        ARMS,
        compare=("shaped", "sparse"),
        seeds=5,
        frames=600_000,
        description=__doc__.splitlines()[0],
        finish=potential_comparison,
    )
