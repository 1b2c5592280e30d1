"""Rounds 7 and 8 of issue 30's pilot: robots held by parked ones. ``doors``, 4 robots, 3M frames,
500 unseen episodes, on two pilot seeds (100 and 101), against ``mb_1500`` on the same seeds.

The failure both ways of acting share most (``mode_failures_*.json``) is a robot held off its goal
by a teammate parked on its own. Each robot's reward is its own, so a parked robot loses by
moving and gains nothing when a teammate gets through. The ``coordination`` term charges every
robot ``w`` times the share of the team not yet arrived, the same for all: making way now pays.
Round 6's pick failed to hold on fresh seeds after one pilot seed, so this round has two. Round 8
charges the held robot instead: ``deadlock`` while it makes no net progress (pushing into a parked
teammate makes none), and round 6's late price at a lower weight, 0.1, so that a robot which stops
pushing loses less time finding its way round. Writes
``mingle/results/parked_pilot.json``::

    python benchmarks/parked_pilot.py --seeds 2 --first-seed 100 --threads 1
"""

from __future__ import annotations

import sys
from pathlib import Path

from mingle.judging import both_ways, cli

sys.path.insert(0, str(Path(__file__).resolve().parent))
from learning_per_frame import ARMS as PILOT  # noqa: E402

ARMS = {"mb_1500": PILOT["mb_1500"]}
ARMS |= {f"mb_1500_coordination_{w:g}": [*PILOT["mb_1500"], f"+env.reward.coordination={w}"] for w in (0.1,)}
ARMS |= {  # round 8
    "mb_1500_deadlock_0.05": [*PILOT["mb_1500"], "+env.reward.deadlock=0.05"],
    "mb_1500_late_filter_cut_0.1": [*PILOT["mb_1500"], "+env.reward.filter_cut=0.1", "train.price_from=0.6"],
}

RULE = (
    "confirm an arm on fresh seeds when the mean of its sampled and mode success beats mb_1500's on each "
    "pilot seed. Fixed before the first evaluation."
)


def finish(results: dict, plots: Path) -> None:
    """Record the rule and, per arm, whether it beats ``mb_1500`` on every pilot seed."""
    base = {r["seed"]: both_ways([r]) for r in results["arms"]["mb_1500"]["seeds"]}
    results["selection_rule"] = RULE
    results["confirm"] = {
        arm: all(both_ways([r]) > base[r["seed"]] for r in data["seeds"])
        for arm, data in results["arms"].items()
        if arm != "mb_1500"
    }
    print("confirm:", results["confirm"])


if __name__ == "__main__":
    about, first = __doc__.splitlines()[0], next(a for a in ARMS if a != "mb_1500")
    cli("parked_pilot", ARMS, compare=(first, "mb_1500"), seeds=2, frames=3_000_000, description=about, finish=finish)
