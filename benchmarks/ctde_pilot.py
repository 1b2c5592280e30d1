"""Where does the centralised critic pay? A pilot over candidate worlds, MAPPO against IPPO,
on pilot seeds (100, 101) that no confirmation uses (issue 29, section 1).

``team_corridor`` (three robots, one team reward, teammates' goals seen only by the state)
gave MAPPO - IPPO -0.025 [-0.095, +0.045] sampled (``mappo_vs_ippo.json``). The candidates
take information away from the robots that the critic's state still has, or make teammates
matter more:

- ``blind``: robots do not observe each other at all (``neighbour_range`` 0.05 m, less than
  two radii: never), so only the LiDAR shows a teammate, while the state has every pose;
- ``six``: six robots in the one corridor, the team's mean reward;
- ``six_blind``: both;
- ``doors_hidden``: three robots on ``doors`` with ``door_beacon=false``: no robot observes
  the doors, whose open flags only the state carries.

Every arm spells out its base (``BASE``: the team reward and the PPO settings of
``team_corridor``), so that a change of the kit's defaults does not move the pilot. 900k frames
a run (a pilot budget, below the 15 minutes a lab run may take), 500 unseen episodes.

The selection rule, fixed before the first pilot result (``RULE``): the candidate with the
largest mean, over its two pilot seeds and the two ways of acting, of MAPPO's minus IPPO's
success; it goes to a confirmation on 5 fresh seeds only if that mean is at least +0.05.
Writes ``mingle/results/ctde_pilot.json``::

    python benchmarks/ctde_pilot.py --seeds 2 --first-seed 100 --threads 1
"""

from __future__ import annotations

from mingle.judging import ACTIONS, cli

BASE = [
    "+experiment=team_corridor",
    "env.team_reward=true",
    "env.num_envs=100",
    "train.frames_per_batch=30000",
    "train.minibatch_size=3000",
    "train.epochs=5",
    "train.lr=3e-4",
    "train.entropy_coeff=1e-2",
]
CANDIDATES = {
    "blind": ["++env.neighbour_range=0.05"],
    "six": ["env.n_agents=6"],
    "six_blind": ["env.n_agents=6", "++env.neighbour_range=0.05"],
    "doors_hidden": ["env.layout=doors", "env.n_agents=3", "++env.door_beacon=false"],
}
ARMS = {f"{c}_{algo}": [f"algo={algo}", *BASE, *extra] for c, extra in CANDIDATES.items() for algo in ("mappo", "ippo")}
RULE = (
    "pick the candidate with the largest mean over its pilot seeds and both ways of acting of MAPPO's minus "
    "IPPO's success; confirm it on 5 fresh seeds only if that mean is >= +0.05 (fixed before the first result)"
)


def finish(results: dict, plots) -> None:
    """Each candidate's MAPPO - IPPO and the rule's pick."""
    results["selection_rule"] = RULE
    gaps = {}
    for c in CANDIDATES:
        a, b = results["arms"].get(f"{c}_mappo"), results["arms"].get(f"{c}_ippo")
        if a and b:
            means = [
                sum(s["evaluation"][m]["success_rate"] for s in arm["seeds"]) / len(arm["seeds"])
                for arm in (a, b)
                for m in ACTIONS
            ]
            gaps[c] = ((means[0] - means[2]) + (means[1] - means[3])) / 2
    results["mappo_minus_ippo"] = gaps
    best = max(gaps, key=gaps.get) if gaps else None
    results["selected"] = best if best is not None and gaps[best] >= 0.05 else None
    print("MAPPO - IPPO by candidate:", {c: round(g, 3) for c, g in gaps.items()}, "selected:", results["selected"])


if __name__ == "__main__":
    pair = ("blind_mappo", "blind_ippo")
    cli("ctde_pilot", ARMS, compare=pair, seeds=2, frames=900_000, description=__doc__.splitlines()[0], finish=finish)
