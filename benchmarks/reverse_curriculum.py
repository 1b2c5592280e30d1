"""Does a curriculum rescue a sparse reward? On ``corridor`` with 2 robots and the sparse reward
(goal bonus and contact penalties only), which learns nothing from scratch in 600k frames
(``shaping_corridor.json``), a reverse curriculum (``curriculum=reverse``: starts near the goal,
moving away as the team succeeds) against training on the full task from the first frame, at
equal frames, both judged on the full task (the layout's own starts) on 500 unseen episodes.

``gentle`` (``curriculum=reverse_gentle``) takes smaller steps and a lower bar, designed after
the pilot of ``reverse`` stalled before the full task. ``BASE`` pins everything the comparison
depends on (issue 29, section 2), so that a change of the kit's defaults does not move it.
Pilot first, on seeds from 100 (``reverse`` stalled, ``gentle`` reached the full task on both
seeds; the pilot's file was renamed ``reverse_curriculum_pilot.json`` once it was written),
then the chosen schedule on 5 fresh seeds, into ``reverse_curriculum.json``::

    python benchmarks/reverse_curriculum.py --seeds 2 --first-seed 100 --threads 1    # the pilot
    python benchmarks/reverse_curriculum.py --seeds 5 --threads 1 --arms gentle scratch \
        --runs benchmarks/checkpoints/reverse
"""

from __future__ import annotations

from mingle.judging import cli

BASE = [
    "env.layout=corridor",
    "env.n_agents=2",
    "env.num_envs=100",
    "+env.reward={progress: 0.0, distance: 0.0, time: 0.0}",
    "train.frames_per_batch=30000",
    "train.minibatch_size=3000",
    "train.epochs=5",
    "train.lr=2e-3",
    "train.entropy_coeff=3e-3",
    "log.gif=false",
    "log.tensorboard=false",
    "log.progress=false",
]
ARMS = {
    "reverse": [*BASE, "curriculum=reverse"],
    "gentle": [*BASE, "curriculum=reverse_gentle"],  # smaller steps, after the pilot of `reverse`
    "scratch": BASE,
}

if __name__ == "__main__":
    cli(
        "reverse_curriculum",
        ARMS,
        compare=("gentle", "scratch"),
        seeds=5,
        frames=1_200_000,
        description=__doc__.splitlines()[0],
        judge_in=BASE,
    )
