"""Round 8's pick confirmed on fresh seeds 0-4: ``doors``, 4 robots, 3M frames, 500 unseen episodes
each, against ``mb_1500`` (the default) on the same seeds, with issue 30's goal (the 5-seed mean
>= 0.9 sampled, >= 0.8 by the mode, >= 0.95 collision-free).

``CHOSEN`` is what ``benchmarks/parked_pilot.py``'s rule passed on pilot seeds 100 and 101: the
safety filter's cut priced at 0.1 from 60% of training on (round 6's weight was 0.25). The
``mb_1500`` arm is the confirmation's (``learning_per_frame_confirm.py``): its runs may be linked
in (``<runs>/parked_confirmation/mb_1500/seed<s>`` ->
``benchmarks/checkpoints/learning_per_frame_confirmation/mb_1500/seed<s>``) rather than trained
again; the harness checks that their configuration matches. Writes
``mingle/results/parked_confirmation.json``::

    python benchmarks/parked_confirm.py --seeds 5 --threads 1 --runs benchmarks/checkpoints
"""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from mingle.judging import cli
from mingle.judging.comparison import paired_differences

sys.path.insert(0, str(Path(__file__).resolve().parent))
from parked_pilot import ARMS  # noqa: E402
from time_to_competence import goal_block, print_goal  # noqa: E402

EARLIER, CHOSEN = "mb_1500", "mb_1500_late_filter_cut_0.1"


def paired_finish(earlier: str, chosen: str) -> Callable[[dict, Path], None]:
    """A confirmation's ``finish``: the goal block (each arm's 5-seed means against issue 30's
    targets) and ``paired``, the per-seed differences ``chosen - earlier``. Runs of one seed
    start from the same weights and episodes (here they are one run until the price starts,
    at 60% of training), so pairing them by seed takes out what the seed alone does."""

    def finish(results: dict, plots: Path) -> None:
        results["goal"] = goal_block(results)
        arms = results["arms"]
        if {earlier, chosen} <= arms.keys():
            results["paired"] = paired_differences(arms[earlier]["seeds"], arms[chosen]["seeds"], ("success_rate",))
        print_goal(results["goal"])

    return finish


finish = paired_finish(EARLIER, CHOSEN)


if __name__ == "__main__":
    cli(
        "parked_confirmation",
        {a: ARMS[a] for a in (EARLIER, CHOSEN)},
        compare=(CHOSEN, EARLIER),
        seeds=5,
        frames=3_000_000,
        description=__doc__.splitlines()[0],
        script="parked_confirm.py",
        finish=finish,
    )
