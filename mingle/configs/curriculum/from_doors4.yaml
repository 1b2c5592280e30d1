# @package _global_
# Continue a doors-4 team (4 robots, `doors`) into the hardest stage: the team first meets
# obstacles and the narrower start strip of `doors_clutter`, then grows to 6 robots with LiDAR
# noise. Its first stage is the doors-4 training itself (8.4M frames), so the frame count of
# this curriculum includes those. The critic is new (pooled, any team size), hence
# train.init_critic=false. The shipped curriculum-doors-6 continued doors-4-original (the team
# shipped as doors-4 before the signal was fixed): `python benchmarks/teams.py train
# curriculum-doors-6` replays it.
algo:
  critic_input: pooled
env:
  num_envs: 120            # x 450 steps (doors_clutter's 45 s horizon) = one batch of whole episodes
train:
  frames_per_batch: 54_000
  minibatch_size: 5_400
curriculum:
  name: from_doors4
  threshold: 0.6          # the four-robot stage is a stepping stone: move on once it is mostly solved
  window: 3
  min_frames: 300_000
  stages:
    - {name: four-cluttered, layout: doors_clutter, n_agents: 4, n_obstacles: 2}
    - {name: six-cluttered, layout: doors_clutter, n_agents: 6, n_obstacles: 2, lidar_noise_std: 0.01}
