env:
  kind: mingle
  layout: doors
  n_agents: 4
  num_envs: 60
  max_steps: null
  robot: burger
  n_rays: 24
  lidar_noise_std: 0.0
  lidar_dropout: 0.0
  safety_filter: true
  team_reward: false
  horizon_as_terminal: false
  reward: {}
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
seed: 3
device: cpu
train:
  frames: 1080000
  init: null
  init_critic: true
  frames_per_batch: 27000
  epochs: 5
  minibatch_size: 2700
  lr: 0.0003
  lr_final: null
  max_grad_norm: 1.0
  gamma: 0.99
  lmbda: 0.95
  clip_epsilon: 0.2
  entropy_coeff: 0.01
  critic_coeff: 1.0
  critic_loss: l2
  penalty_warmup: 0.0
  penalty_start: 1.0
  normalize_advantage: true
log:
  dir: benchmarks/checkpoints/curriculum_vs_scratch/curriculum
  name: seed3
  csv: true
  tensorboard: false
  wandb: false
  progress: false
  gif: false
  gif_steps: null
  checkpoint_every: 10
  eval_episodes: 0
curriculum:
  name: student
  threshold: 0.6
  window: 3
  min_frames: 162000
  stages:
  - name: two-open
    layout: doors_clutter
    n_agents: 2
    n_obstacles: 0
    door_open_fraction: 0.8
    goal_spacing: 0.5
  - name: four-open
    layout: doors_clutter
    n_agents: 4
    n_obstacles: 1
    door_open_fraction: 0.65
    goal_spacing: 0.4
  - name: four-cluttered
    layout: doors_clutter
    n_agents: 4
    n_obstacles: 2
