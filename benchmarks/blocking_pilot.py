"""Rounds 9 and 10 of issue 30's pilot: the parked robot pays. ``doors``, 4 robots, 3M frames, 500 unseen
episodes, on pilot seeds 100 and 101, against ``mb_1500`` trained again on the same seeds.

Rounds 7 and 8 charged the whole team (``coordination``) or the held robot (``deadlock``, a late
``filter_cut``); none charged the robot in the way. ``blocking`` does: a robot on its goal pays
``w`` per step while a teammate within ``spacing`` of it is held (no net progress over
``deadlock_s``, as ``deadlock`` counts it), so stepping aside pays for the one that parked, and
nothing is charged while the teammate gets on. Round 10 adds round 8's late price, which
teaches the held robot to stop pushing. The rule is round 8's (:func:`parked_pilot.finish`),
fixed before the evaluation. Writes ``mingle/results/blocking_pilot.json``::

    python benchmarks/blocking_pilot.py --seeds 2 --first-seed 100 --threads 1
"""

from __future__ import annotations

import sys
from pathlib import Path

from mingle.judging import cli

sys.path.insert(0, str(Path(__file__).resolve().parent))
from parked_pilot import ARMS as ROUND_8  # noqa: E402
from parked_pilot import finish  # noqa: E402

ARMS = {"mb_1500": ROUND_8["mb_1500"], "mb_1500_blocking_0.1": [*ROUND_8["mb_1500"], "+env.reward.blocking=0.1"]}
LATE = ROUND_8["mb_1500_late_filter_cut_0.1"][len(ROUND_8["mb_1500"]) :]  # round 8's late price
ARMS["mb_1500_blocking_0.1_late_filter_cut_0.1"] = [*ARMS["mb_1500_blocking_0.1"], *LATE]  # round 10

if __name__ == "__main__":
    cli(
        "blocking_pilot",
        ARMS,
        compare=("mb_1500_blocking_0.1", "mb_1500"),
        seeds=2,
        frames=3_000_000,
        description=__doc__.splitlines()[0],
        finish=finish,
    )
