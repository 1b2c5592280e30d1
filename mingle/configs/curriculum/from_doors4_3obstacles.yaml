# @package _global_
# The first form of `from_doors4`, with 3 obstacles per stage, a 0.7 threshold and 600k
# frames at least per stage: the first two runs of the shipped curriculum-doors-6 team
# (cd6-a, cd6-b) trained with it before it became today's `from_doors4` (2 obstacles).
# benchmarks/teams.py replays that chain; nothing else uses this file.
algo:
  critic_input: pooled
env:
  num_envs: 120            # x 450 steps (doors_clutter's 45 s horizon) = one batch of whole episodes
train:
  frames_per_batch: 54_000
  minibatch_size: 5_400
curriculum:
  name: from_doors4_3obstacles
  threshold: 0.7
  window: 3
  min_frames: 600_000
  stages:
    - {name: four-cluttered, layout: doors_clutter, n_agents: 4, n_obstacles: 3}
    - {name: six-cluttered, layout: doors_clutter, n_agents: 6, n_obstacles: 3, lidar_noise_std: 0.01}
