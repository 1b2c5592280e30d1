# @package _global_
# The default curriculum: from 2 robots in an uncluttered doors world with long-open doors
# and spread-out goals, to the hardest stage, 6 robots among 2 obstacles, the doors' own
# timing and noisy LiDAR. `python -m mingle train curriculum=default`.
# The team grows, so the critic must accept any number of robots: the pooled critic
# (mingle/training/models.py) summarises the team with a mean and a max over robots.
algo:
  critic_input: pooled
env:
  num_envs: 120            # x 450 steps (doors_clutter's 45 s horizon) = one batch of whole episodes
train:
  frames_per_batch: 54_000
  minibatch_size: 5_400
curriculum:
  name: default
  threshold: 0.75          # rolling success rate that promotes to the next stage
  window: 3                # iterations in the rolling average
  min_frames: 300_000      # dwell: frames on a stage before it can be left
  stages:
    - {name: two-open, layout: doors_clutter, n_agents: 2, n_obstacles: 0, door_open_fraction: 0.8, goal_spacing: 0.5}
    - {name: four-sparse, layout: doors_clutter, n_agents: 4, n_obstacles: 1, door_open_fraction: 0.65, goal_spacing: 0.4}
    - {name: six-cluttered, layout: doors_clutter, n_agents: 6, n_obstacles: 2, lidar_noise_std: 0.01}
