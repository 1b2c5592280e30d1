# @package _global_
# A curriculum a student can run in one lab: four robots in doors_clutter, reached from two
# robots with long-open doors and spread-out goals. `benchmarks/curriculum_vs_scratch.py`
# compares it with training on the last stage from the first frame, at equal frames.
# The team grows, so the critic is the pooled one (any number of robots); the scratch arm
# uses it too, so the two arms differ only in the worlds they train on.
algo:
  critic_input: pooled
env:
  num_envs: 60             # x 450 steps (doors_clutter's 45 s horizon) = one batch of whole episodes
train:
  frames: 1_080_000        # 40 batches: about 7 minutes on one CPU core
  frames_per_batch: 27_000
  minibatch_size: 2_700
  lr: 3.0e-4               # the step size and entropy bonus benchmarks/curriculum_vs_scratch.py was measured with
  entropy_coeff: 1.0e-2
curriculum:
  name: student
  threshold: 0.6           # a stepping stone: move on once it is mostly solved
  window: 3                # iterations in the rolling average
  min_frames: 162_000      # dwell: 6 batches on a stage before it can be left
  stages:
    - {name: two-open, layout: doors_clutter, n_agents: 2, n_obstacles: 0, door_open_fraction: 0.8, goal_spacing: 0.5}
    - {name: four-open, layout: doors_clutter, n_agents: 4, n_obstacles: 1, door_open_fraction: 0.65, goal_spacing: 0.4}
    - {name: four-cluttered, layout: doors_clutter, n_agents: 4, n_obstacles: 2}
