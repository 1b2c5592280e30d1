env:
  kind: mingle
  layout: doors
  n_agents: 4
  num_envs: 120
  max_steps: null
  robot: burger
  n_rays: 24
  lidar_noise_std: 0.0
  lidar_dropout: 0.0
  safety_filter: true
  team_reward: false
  horizon_as_terminal: true
  reward:
    progress: 0.0
    distance: 0.0
    distance_progress: 10.0
  time_in_state: false
algo:
  name: mappo
  critic: centralised
  critic_input: pooled
  share_actor: true
  share_critic: true
  depth: 2
  num_cells: 128
  activation: tanh
  normalise_obs: true
  value_norm: true
seed: 2
device: cpu
train:
  frames: 6480000
  init: /work/main/benchmarks/checkpoints/teams/curriculum-doors-6/seed2/cd6-b/checkpoints/final.pt
  init_critic: true
  frames_per_batch: 54000
  epochs: 5
  minibatch_size: 5400
  lr: 0.0003
  lr_final: null
  max_grad_norm: 1.0
  gamma: 0.99
  lmbda: 0.95
  clip_epsilon: 0.2
  entropy_coeff: 0.01
  entropy_final: null
  critic_coeff: 1.0
  critic_loss: l2
  penalty_warmup: 0.0
  penalty_start: 1.0
  normalize_advantage: true
log:
  dir: /work/main/benchmarks/checkpoints/teams/curriculum-doors-6/seed2
  name: cd6-c
  csv: true
  tensorboard: true
  wandb: false
  progress: true
  gif: false
  gif_steps: null
  checkpoint_every: 10
  eval_episodes: 0
curriculum:
  name: from_doors4
  threshold: 0.6
  window: 3
  min_frames: 300000
  stages:
  - name: four-cluttered
    layout: doors_clutter
    n_agents: 4
    n_obstacles: 2
  - name: six-cluttered
    layout: doors_clutter
    n_agents: 6
    n_obstacles: 2
    lidar_noise_std: 0.01
