"""Curriculum against scratch at a student's scale: four robots in ``doors_clutter``, equal frames.

Both arms train MAPPO with the pooled critic on 60 environments x 450 steps per batch for
the same frames; they differ only in the worlds they train on:

* **curriculum**: ``curriculum=student``, from two robots with long-open doors and spread
  goals, through four robots with one obstacle, to the last stage;
* **scratch**: the last stage (four robots, two obstacles, the doors' own timing) from the
  first frame.

Every final policy is judged on the last stage, whichever stage its run ended on, on 500
unseen episodes per seed (sampled and mode). Writes ``mingle/results/curriculum_vs_scratch.json``
(per seed, t-intervals over seeds, Welch's interval of the difference and the difference the
seeds could detect) and ``benchmarks/results/curriculum_vs_scratch.png``. A run takes about
7 minutes on one CPU core; runs go to ``runs/curriculum_vs_scratch/<arm>/seed<s>``.

    python benchmarks/curriculum_vs_scratch.py                 # 5 seeds x 1.08M frames per arm
    python benchmarks/curriculum_vs_scratch.py --seeds 5 --eval-only
"""

from __future__ import annotations

from mingle.judging import cli

LAST_STAGE = ["env.layout=doors_clutter", "env.n_agents=4", "+env.n_obstacles=2"]
ARMS = {
    "curriculum": ["curriculum=student"],
    # the student curriculum's batch, critic and budget, on its last stage from the start
    "scratch": ["curriculum=student", "curriculum.stages=[]", *LAST_STAGE],
}

if __name__ == "__main__":
    cli(
        "curriculum_vs_scratch",
        ARMS,
        compare=("curriculum", "scratch"),
        seeds=5,
        frames=1_080_000,
        description=__doc__.splitlines()[0],
        judge_in=["curriculum=student", *LAST_STAGE],
    )
