"""What the fixed learning signal buys: ``doors``, 4 robots, the default configuration from
scratch, with the fixes and without, the same seeds and frames, judged on unseen episodes.

``tuned`` is the fixed signal with the step size and entropy bonus that
``benchmarks/tuning_doors.py`` chose (``train.lr=2e-3``, ``train.entropy_coeff=3e-3``); every arm
pins the minibatch of 6,000 it ran with (``OLD_MINIBATCH``; today's 1,500 is measured on the same
seeds by ``benchmarks/learning_per_frame_confirm.py``).
``fixed`` and ``original`` keep the earlier step size and entropy bonus (``UNTUNED``) and differ
only in the signal: ``fixed`` has the horizon as truncation with GAE bootstrapping there, the
time left in the critic's state, ``progress`` potential-based for gamma plus the named
``distance`` cost; ``original`` restores the kit's earlier signal by options (horizon as
terminal, no time in the state, ``progress = 10 (d_prev - d)``), which
``tests/test_original_signal.py`` checks against the earlier kit (to a tolerance: the record
comes from another CPU). ``tuned`` against
``fixed`` measures the tuning (``comparison``), ``fixed`` against ``original`` the signal
(``signal_comparison``). The goal, on the
mean over seeds: success >= 0.9 sampled and >= 0.8 by the mode, collision-free >= 0.95, within
3M frames. Writes ``mingle/results/time_to_competence.json`` (with a ``goal`` block) and
``benchmarks/results/time_to_competence.png``; runs go to ``runs/time_to_competence/<arm>/seed<s>``.

    python benchmarks/time_to_competence.py                  # 5 seeds x 3M frames per arm
    python benchmarks/time_to_competence.py --seeds 3 --eval-only   # judge the finished runs
"""

from __future__ import annotations

from pathlib import Path

from mingle.judging import cli, compare_arms
from mingle.training.config import OLD_MINIBATCH, ORIGINAL_SIGNAL, UNTUNED

ARMS = {
    "tuned": [*OLD_MINIBATCH],
    "fixed": [*UNTUNED, *OLD_MINIBATCH],
    "original": [*UNTUNED, *ORIGINAL_SIGNAL, *OLD_MINIBATCH],
}
GOAL = {"success_rate/sampled": 0.9, "success_rate/mode": 0.8, "collision_free_rate/sampled": 0.95}


def goal_block(results: dict) -> dict:
    """Each goal's target and each arm's mean over seeds, and whether it is met."""
    out = {}
    for key, target in GOAL.items():
        metric, mode = key.split("/")
        for arm, data in results["arms"].items():
            values = [s["evaluation"][mode][metric] for s in data["seeds"]]
            mean = sum(values) / len(values)
            out.setdefault(key, {"target": target})[arm] = {"mean": mean, "met": mean >= target}
    return out


def print_goal(block: dict) -> None:
    """One line per goal: its target and each arm's mean, met or missed."""
    for key, row in block.items():
        arms = ", ".join(
            f"{a} {v['mean']:.3f} ({'met' if v['met'] else 'missed'})" for a, v in row.items() if a != "target"
        )
        print(f"goal {key} >= {row['target']}: {arms}")


def finish(results: dict, plots: Path) -> None:
    """The goal block, and the signal's own effect at the untuned step size."""
    results["goal"] = goal_block(results)
    if {"fixed", "original"} <= set(results["arms"]):
        fixed, original = results["arms"]["fixed"]["seeds"], results["arms"]["original"]["seeds"]
        results["signal_comparison"] = compare_arms("fixed", fixed, "original", original)
    print_goal(results["goal"])


if __name__ == "__main__":
    cli(
        "time_to_competence",
        ARMS,
        compare=("tuned", "fixed"),
        seeds=5,
        frames=3_000_000,
        description=__doc__.splitlines()[0],
        finish=finish,
    )
