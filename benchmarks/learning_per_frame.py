"""Learning per frame (issue 30's pilot): ``doors``, 4 robots, 3M frames, 500 unseen episodes.

Arms: batch / epochs / minibatch / lambda; ``default`` 60k / 5 / 6,000 (2,500 steps in 3M); ``mb_1500``,
``mb_750``, ``mb_375``: 4, 8, 16 times the steps; ``batch_*``: fresher data (GAE bootstraps at a batch's
end). On ``mb_1500`` for robots held by parked ones: the neighbour's motion, the team reward; round 2:
schedules; 3: the filter's cut priced (1 as a contact); 4: ``mb_750``, a smaller price; 5: the cut priced
only with a teammate near (``crowd_cut``), and GAE's lambda; 6: prices from 0.6 of training on.

Pilot seed 100 (>= 100: never a confirmation's); ``RULE`` picks; writes ``results/learning_per_frame.json``::

    python benchmarks/learning_per_frame.py --seeds 1 --first-seed 100 --threads 1
"""

from __future__ import annotations

from mingle.judging import benchmark_results, both_ways, cli, results_folder


def setting(batch: int, epochs: int, minibatch: int, lmbda: float = 0.95) -> list[str]:
    """An arm's overrides: frames per batch, epochs, minibatch size and GAE's lambda."""
    keys = ("frames_per_batch", "epochs", "minibatch_size", "lmbda")
    return [f"train.{k}={v}" for k, v in zip(keys, (batch, epochs, minibatch, lmbda), strict=True)]


ARMS = {
    "default": setting(60_000, 5, 6_000),
    "mb_1500": setting(60_000, 5, 1_500),
    "mb_750": setting(60_000, 5, 750),
    "mb_375": setting(60_000, 5, 375),
    "batch_30k": setting(30_000, 5, 1_500),
    "batch_12k": setting(12_000, 4, 1_200),
    "batch_30k_lambda_0.9": setting(30_000, 5, 1_500, 0.9),
    "mb_1500_neighbour_motion": [*setting(60_000, 5, 1_500), "+env.neighbour_motion=true"],
    "mb_1500_team_reward": [*setting(60_000, 5, 1_500), "env.team_reward=true"],
    "mb_1500_entropy_to_0": [*setting(60_000, 5, 1_500), "train.entropy_final=0.0"],
    "mb_1500_lr_to_2e-4": [*setting(60_000, 5, 1_500), "train.lr_final=2e-4"],
    "mb_1500_anneal": [*setting(60_000, 5, 1_500), "train.entropy_final=0.0", "train.lr_final=2e-4"],
    "mb_1500_filter_cut_0.25": [*setting(60_000, 5, 1_500), "+env.reward.filter_cut=0.25"],
    "mb_1500_filter_cut_1": [*setting(60_000, 5, 1_500), "+env.reward.filter_cut=1.0"],
    "mb_1500_filter_cut_0.05": [*setting(60_000, 5, 1_500), "+env.reward.filter_cut=0.05"],
    "mb_1500_crowd_cut_0.25": [*setting(60_000, 5, 1_500), "+env.reward.crowd_cut=0.25"],
    "mb_1500_crowd_cut_1": [*setting(60_000, 5, 1_500), "+env.reward.crowd_cut=1.0"],
    "mb_1500_lambda_0.9": setting(60_000, 5, 1_500, 0.9),
    "mb_1500_lambda_0.99": setting(60_000, 5, 1_500, 0.99),
}
LATE = (("filter_cut", 0.25), ("filter_cut", 1.0), ("crowd_cut", 1.0))  # round 6: priced from 1.8M frames on
ARMS |= {f"mb_1500_late_{t}_{w:g}": [*ARMS["mb_1500"], f"+env.reward.{t}={w}", "train.price_from=0.6"] for t, w in LATE}
RULE = (
    "confirm the arm with the highest mean of sampled and mode success on the pilot seed among the arms "
    "whose training costs at most 1.25 times the default's wall time (the default's 3M frames take 744-985 s "
    "alone on one thread, time_to_competence.json, so such an arm stays near 15 minutes a run). Fixed before "
    "the first pilot evaluation. The cost is benchmarks/update_cost.py's same-process projection where it "
    "measured the arm (or the arm whose world differs only by an option, TWIN), else the pilot's wall time "
    "over the default's: the pilot's wall times came under uneven load (load average 4-7), so the "
    "same-process measure, added after the first pilot evaluation, replaces them where it exists."
)
WALL_RATIO, TWIN = 1.25, {a: "mb_1500" for a in ARMS if a.startswith("mb_1500_")}  # TWIN: mb_1500's update


def finish(results: dict, plots) -> None:
    """Record the selection rule, each arm's cost and what the rule picks."""
    results["selection_rule"] = RULE
    arms = results["arms"]
    wall = {a: max(s["wall_s"] for s in d["seeds"]) for a, d in arms.items()}
    wall = {a: w / wall["default"] for a, w in wall.items()}
    fair = benchmark_results("update_cost")["over_default"] if (results_folder() / "update_cost.json").is_file() else {}
    results["cost"] = {a: fair.get(TWIN.get(a, a), wall[a]) for a in arms}
    fast = [a for a in arms if results["cost"][a] <= WALL_RATIO]
    results["selected"] = max(fast, key=lambda a: both_ways(arms[a]["seeds"])) if fast else None
    print("cost:", results["cost"], "selected:", results["selected"])


if __name__ == "__main__":
    pair, about = ("mb_1500", "default"), __doc__.splitlines()[0]
    cli("learning_per_frame", ARMS, compare=pair, seeds=1, frames=3_000_000, description=about, finish=finish)
