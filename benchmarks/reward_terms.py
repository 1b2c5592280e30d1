"""The assignment's reward refinements, each measured on the failure it is meant to fix (issue 29, 3).

Two worlds, each with one base arm that every term's arm extends (``BASE``, spelled out so that
a change of the kit's defaults does not move the comparison), 600k frames a run:

- ``crowd``: three robots through ``corridor``'s 0.6 m passage. They bunch up and queue. (It was
  four at first; that base arm's training success was 0.02 at 420k of the first pilot run's 600k
  frames, too low to judge success by, so it became three before any evaluation.)
  ``spacing`` targets ``crowded`` (share of robot-steps with a gap under 0.3 m), ``deadlock``
  targets ``deadlock_rate``, ``coordination`` targets ``mean_time_to_goal_s``.
- ``tight``: two robots, ``goal_radius`` 0.05 m. A robot arrives and drifts off its goal.
  ``overshoot`` and ``occupancy`` target ``overshoots`` (times a robot left its goal after arriving).

Each term runs at two weights. The screen runs pilot seeds 200-202; ``RULE`` is fixed before the
first result. Confirmation seeds are 0-4, and only the terms that pass the screen run there.
Writes ``mingle/results/reward_terms.json``::

    python benchmarks/reward_terms.py --seeds 3 --first-seed 200 --episodes 200 --threads 1
"""

from __future__ import annotations

from mingle.judging import ACTIONS, cli, compare_arms
from mingle.judging.plots import plot_term_effects

BASE = [
    "env.layout=corridor",
    "env.num_envs=100",
    "train.frames_per_batch=30000",
    "train.minibatch_size=3000",
    "train.epochs=5",
    "train.lr=3e-4",
    "train.entropy_coeff=1e-2",
    "log.gif=false",
]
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
RULE = (
    "per term, the weight with the lower mean (over pilot seeds and both ways of acting) of its target metric; "
    "the term passes the screen if at that weight the target is at least 10% below its world's base arm and the "
    "mean success falls by at most 0.05; only terms that pass are confirmed on seeds 0-4 (fixed before any result)"
)


def finish(results: dict, plots) -> None:
    """Per term: the weight chosen, its effect on its target and on success against the base."""
    arms, results["selection_rule"], rows = results["arms"], RULE, {}

    def mean(arm: str, metric: str) -> float:
        values = [s["evaluation"][a][metric] for s in arms[arm]["seeds"] for a in ACTIONS]
        return sum(values) / len(values)

    for t, (w, target, xs) in TERMS.items():
        tried = [f"{t}_{x}" for x in xs if f"{t}_{x}" in arms]
        if not tried or f"{w}_base" not in arms:
            continue
        best, base = min(tried, key=lambda a: mean(a, target)), f"{w}_base"
        gain, cost = (
            1 - mean(best, target) / max(mean(base, target), 1e-9),
            mean(base, "success_rate") - mean(best, "success_rate"),
        )
        rows[t] = {"world": w, "target": target, "arm": best, "base_target": mean(base, target)}
        rows[t] |= {"target_reduction": gain, "success_drop": cost}
        rows[t]["passes"] = gain >= 0.10 and cost <= 0.05
        rows[t]["target_comparison"] = compare_arms(best, arms[best]["seeds"], base, arms[base]["seeds"], target)
        rows[t]["success_comparison"] = compare_arms(best, arms[best]["seeds"], base, arms[base]["seeds"])
        print(f"{t}: {best} {target} {gain:+.0%} vs base, success {-cost:+.3f}, passes={rows[t]['passes']}")
    results["terms"] = rows
    if rows:
        plot_term_effects(results, plots / "reward_terms_effects.png")


if __name__ == "__main__":
    about = __doc__.splitlines()[0]
    cli(
        "reward_terms",
        ARMS,
        compare=("spacing_0.5", "crowd_base"),
        seeds=3,
        frames=600_000,
        description=about,
        finish=finish,
    )
