"""The assignment's reward refinements, each on the failure it is meant to fix (issue 29, 3).

Two worlds, each with a base arm (``BASE``, spelled out) that its terms extend, 600k frames a run:
``crowd``, three robots through ``corridor``'s 0.6 m passage (four at first: that base trained
to 0.02 success by 420k frames, so it became three before any evaluation), where ``spacing``
targets ``crowded``, ``deadlock`` ``deadlock_rate`` and ``coordination`` ``mean_time_to_goal_s``;
``tight``, two robots with a 0.05 m ``goal_radius``, where ``overshoot`` and ``occupancy``
target ``overshoots``. Each term trains at two weights on pilot seed 200; the one ``choose``
picks from the training logs goes on to seeds 201-202. ``RULE`` was fixed before any
evaluation; confirmation (seeds 0-4) is for the terms that pass. Writes ``reward_terms.json``::

    python benchmarks/reward_terms.py --seeds 1 --first-seed 200 --runs runs/pilots --train-only
    python benchmarks/reward_terms.py --seeds 3 --first-seed 200 --runs runs/pilots --episodes 200 --arms ...
"""

from __future__ import annotations

from pathlib import Path

from mingle.judging import benchmark_results, cli
from mingle.judging.plots import plot_term_effects
from mingle.judging.terms import confirm_into, pick_by_logs, term_effect

BASE = (
    "env.layout=corridor env.num_envs=100 train.frames_per_batch=30000 train.minibatch_size=3000 train.epochs=5 "
    "train.lr=3e-4 train.entropy_coeff=1e-2 log.gif=false"
).split()
WORLDS = {"crowd": ["env.n_agents=3"], "tight": ["env.n_agents=2", "++env.goal_radius=0.05"]}
TERMS = {  # term: (world, target metric (lower is better), the two weights)
    "spacing": ("crowd", "crowded", (0.1, 0.5)),
    "deadlock": ("crowd", "deadlock_rate", (0.05, 0.2)),
    "coordination": ("crowd", "mean_time_to_goal_s", (0.02, 0.1)),
    "overshoot": ("tight", "overshoots", (0.1, 0.5)),
    "occupancy": ("tight", "overshoots", (0.02, 0.1)),
}
ARMS = {f"{w}_base": [*BASE, *extra] for w, extra in WORLDS.items()}
ARMS |= {f"{t}_{x}": [*ARMS[f"{w}_base"], f"+env.reward.{t}={x}"] for t, (w, _, xs) in TERMS.items() for x in xs}
GAIN, DROP = 0.10, 0.05  # the screen's bar: the target at least 10% lower, success at most 0.05 lower
RULE = (
    "per term, the weight with the lower mean target over the last 3 training batches of pilot seed 200 goes on "
    "to seeds 201-202; the term passes the screen if there the target (mean over 3 seeds and both ways of acting) "
    "is at least 10% below its world's base arm and the mean success falls by at most 0.05; only terms that pass "
    "are confirmed on seeds 0-4 (fixed before any evaluation)"
)


def choose(runs: str | Path = "runs/pilots") -> dict[str, dict]:
    """Per term, its target in the last three training batches of seed 200 at each weight, and the pick."""
    out = {}
    for t, (_, target, xs) in TERMS.items():
        folders = {f"{t}_{x}": Path(runs) / "reward_terms" / f"{t}_{x}" / "seed200" for x in xs}
        if all((f / "progress.csv").is_file() for f in folders.values()):
            arm, seen = pick_by_logs(folders, target)
            out[t] = {"target": target, "last_batches": seen, "arm": arm}
    return out


def finish(results: dict, plots: Path) -> None:
    """Per term: the weight chosen, its effect on its target and on success against the base;
    on confirmation seeds (below 100), the passing terms' effects kept beside the screen."""
    if all(s["seed"] < 100 for arm in results["arms"].values() for s in arm["seeds"]):
        merged = confirm_into(benchmark_results("reward_terms"), dict(results), GAIN, DROP)
        results.clear()
        results.update(merged)
        return
    results["selection_rule"], results["weight_choice"], results["terms"] = RULE, choose(), {}
    for t, (w, target, _) in TERMS.items():
        arm = results["weight_choice"].get(t, {}).get("arm")
        if arm in results["arms"] and f"{w}_base" in results["arms"]:
            row = term_effect(results["arms"], arm, f"{w}_base", target, min_gain=GAIN, max_drop=DROP)
            results["terms"][t] = {"world": w, **row}
            print(f"{t}: {arm} {target} {row['target_reduction']:+.0%}, passes={row['passes']}")
    if results["terms"]:
        plot_term_effects(results, plots / "reward_terms_effects.png")


if __name__ == "__main__":
    pair, about = ("spacing_0.5", "crowd_base"), __doc__.splitlines()[0]
    cli("reward_terms", ARMS, compare=pair, seeds=3, frames=600_000, description=about, finish=finish)
