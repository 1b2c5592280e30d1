"""Round 10's pick confirmed on fresh seeds 0-4: ``doors``, 4 robots, 3M frames, 500 unseen episodes
each, against ``mb_1500`` (the default) on the same seeds, with issue 30's goal (the 5-seed mean
>= 0.9 sampled, >= 0.8 by the mode, >= 0.95 collision-free).

``CHOSEN`` is what ``benchmarks/blocking_pilot.py``'s rule passed on pilot seeds 100 and 101:
``blocking`` at 0.1 (the parked robot pays while a held teammate is beside it) with round 8's
late price (``filter_cut`` at 0.1 from 60% of training on). The ``mb_1500`` arm is the
confirmation's (``learning_per_frame_confirm.py``), linked in
(``<runs>/blocking_confirmation/mb_1500/seed<s>`` ->
``benchmarks/checkpoints/learning_per_frame_confirmation/mb_1500/seed<s>``) rather than trained
again; the harness checks that their configuration matches. Writes
``mingle/results/blocking_confirmation.json``::

    python benchmarks/blocking_confirm.py --seeds 5 --threads 1 --runs benchmarks/checkpoints
"""

from __future__ import annotations

import sys
from pathlib import Path

from mingle.judging import cli

sys.path.insert(0, str(Path(__file__).resolve().parent))
from blocking_pilot import ARMS  # noqa: E402
from parked_confirm import paired_finish  # noqa: E402

EARLIER, CHOSEN = "mb_1500", "mb_1500_blocking_0.1_late_filter_cut_0.1"

if __name__ == "__main__":
    cli(
        "blocking_confirmation",
        {a: ARMS[a] for a in (EARLIER, CHOSEN)},
        compare=(CHOSEN, EARLIER),
        seeds=5,
        frames=3_000_000,
        description=__doc__.splitlines()[0],
        script="blocking_confirm.py",
        finish=paired_finish(EARLIER, CHOSEN),
    )
