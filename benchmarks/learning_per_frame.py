"""Learning per frame on ``doors`` with 4 robots: what sets the gradient steps per frame and the
freshness of the data, at 3M frames, judged on 500 unseen episodes (issue 30's pilot).

The default does 60,000 frames per iteration (200 environments x 300 steps), 5 epochs of 10
minibatches of 6,000: 2,500 gradient steps in 3M frames. The update's arithmetic grows with
epochs x frames, not with the number of minibatches, so smaller minibatches buy gradient steps at
almost no extra wall time; smaller batches make the data fresher (more iterations, each of a
shorter stretch of every episode; GAE bootstraps with the critic where a batch ends mid-episode).
Every arm spells out all four settings, so that it stays what was run when the defaults change:

- ``default``: 60k / 5 epochs / 6,000 (2,500 steps), today's default;
- ``mb_1500``: 60k / 5 / 1,500 (10,000 steps), four times the steps on the same data;
- ``batch_30k``: 30k / 5 / 1,500 (10,000 steps), as many steps, on data twice as fresh;
- ``batch_12k``: 12k / 4 / 1,200 (10,000 steps), the freshest, with fewer passes;
- ``batch_30k_lambda_0.9``: ``batch_30k`` with GAE's lambda 0.9 (a shorter-sighted advantage).

The pilot runs seed 100 (seeds >= 100 are never used by a confirmation); the arm to confirm is
the one with the highest mean of sampled and mode success among those whose wall time stays
within 1.25 times the default's (``RULE``, recorded in the results file).
Writes ``mingle/results/learning_per_frame.json``::

    python benchmarks/learning_per_frame.py --seeds 1 --first-seed 100 --threads 1
"""

from __future__ import annotations

from mingle.judging import cli


def setting(batch: int, epochs: int, minibatch: int, lmbda: float = 0.95) -> list[str]:
    """An arm's overrides: frames per batch, epochs, minibatch size and GAE's lambda."""
    return [
        f"train.frames_per_batch={batch}",
        f"train.epochs={epochs}",
        f"train.minibatch_size={minibatch}",
        f"train.lmbda={lmbda}",
    ]


ARMS = {
    "default": setting(60_000, 5, 6_000),
    "mb_1500": setting(60_000, 5, 1_500),
    "batch_30k": setting(30_000, 5, 1_500),
    "batch_12k": setting(12_000, 4, 1_200),
    "batch_30k_lambda_0.9": setting(30_000, 5, 1_500, 0.9),
}
RULE = (
    "confirm the arm with the highest mean of sampled and mode success on the pilot seed among the arms "
    "whose training wall time is at most 1.25 times the default arm's in the same pilot (the default's 3M "
    "frames take 744-985 s alone on one thread, time_to_competence.json, so such an arm stays near 15 minutes "
    "a run). Fixed before the first pilot evaluation; the threshold was at first 900 s absolute and was made "
    "relative, before any evaluation, because the pilot shares the machine with other work."
)
WALL_RATIO = 1.25


def finish(results: dict, plots) -> None:
    """Record the selection rule and what it picks."""
    results["selection_rule"] = RULE

    def score(arm: dict) -> float:
        ev = [s["evaluation"] for s in arm["seeds"]]
        return sum(e["sampled"]["success_rate"] + e["mode"]["success_rate"] for e in ev) / (2 * len(ev))

    arms = results["arms"]
    limit = WALL_RATIO * max(s["wall_s"] for s in arms["default"]["seeds"]) if "default" in arms else float("inf")
    fast = {a: d for a, d in arms.items() if max(s["wall_s"] for s in d["seeds"]) <= limit}
    results["selected"] = max(fast, key=lambda a: score(fast[a])) if fast else None
    print("selected:", results["selected"])


if __name__ == "__main__":
    pair, about = ("mb_1500", "default"), __doc__.splitlines()[0]
    cli("learning_per_frame", ARMS, compare=pair, seeds=1, frames=3_000_000, description=about, finish=finish)
