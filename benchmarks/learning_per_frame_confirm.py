"""The learning-per-frame pilot's pick confirmed on fresh seeds 0-4: ``doors``, 4 robots, 3M
frames, 500 unseen episodes each, against the default, with issue 30's goal (the 5-seed mean
>= 0.9 sampled, >= 0.8 by the mode, >= 0.95 collision-free).

``EARLIER`` is what ``benchmarks/learning_per_frame.py``'s rule picked from the pilot's first three
arms (``default``, ``mb_1500``, ``batch_30k``, seed 100) once their cost was measured side by side
(``benchmarks/update_cost.py``), and is now the default; ``CHOSEN`` is what it picked after round 6,
judged against ``EARLIER`` (``comparison``; ``earlier`` keeps ``EARLIER`` against ``default``).
The arms spell out their settings, as in the pilot. The ``default`` arm is the configuration and
the seeds of ``time_to_competence``'s ``tuned`` arm: its runs may be linked in
(``runs/<name>/default/seed<s>`` -> ``benchmarks/checkpoints/time_to_competence/tuned/seed<s>``)
rather than trained again; the harness checks that their configuration matches.
Writes ``mingle/results/learning_per_frame_confirmation.json``::

    python benchmarks/learning_per_frame_confirm.py --seeds 5 --threads 1
"""

from __future__ import annotations

import sys
from pathlib import Path

from mingle.judging import cli, compare_arms

sys.path.insert(0, str(Path(__file__).resolve().parent))
from learning_per_frame import ARMS  # noqa: E402
from time_to_competence import goal_block, print_goal  # noqa: E402

EARLIER, CHOSEN = "mb_1500", "mb_1500_late_filter_cut_0.25"


def finish(results: dict, plots: Path) -> None:
    """The goal block (each arm's 5-seed means against issue 30's targets) and ``earlier``, the
    comparison that made ``EARLIER`` the default (it against ``default``)."""
    results["goal"] = goal_block(results)
    arms = results["arms"]
    if {EARLIER, "default"} <= arms.keys():
        results["earlier"] = compare_arms(EARLIER, arms[EARLIER]["seeds"], "default", arms["default"]["seeds"])
    print_goal(results["goal"])


if __name__ == "__main__":
    cli(
        "learning_per_frame_confirmation",
        {a: ARMS[a] for a in ("default", EARLIER, CHOSEN)},
        compare=(CHOSEN, EARLIER),
        seeds=5,
        frames=3_000_000,
        description=__doc__.splitlines()[0],
        script="learning_per_frame_confirm.py",
        finish=finish,
    )
