env:
  kind: mingle
  layout: doors
  n_agents: 4
  robot: burger
  n_rays: 24
  lidar_noise_std: 0.0
  lidar_dropout: 0.0
  team_reward: false
  max_steps: null
  gamma: 0.99
  safety_filter: true
  reward:
    blocking: 0.1
    filter_cut: 0.1
  num_envs: 200
  horizon_as_terminal: false
algo:
  name: mappo
  critic: centralised
  critic_input: state
  share_actor: true
  share_critic: true
  depth: 2
  num_cells: 128
  activation: tanh
  normalise_obs: true
  value_norm: true
seed: 1
device: cpu
train:
  frames: 3000000
  init: null
  init_critic: true
  frames_per_batch: 60000
  epochs: 5
  minibatch_size: 1500
  lr: 0.002
  lr_final: null
  max_grad_norm: 1.0
  gamma: 0.99
  lmbda: 0.95
  clip_epsilon: 0.2
  entropy_coeff: 0.003
  entropy_final: null
  critic_coeff: 1.0
  critic_loss: l2
  penalty_warmup: 0.0
  penalty_start: 1.0
  price_from: 0.6
  normalize_advantage: true
log:
  dir: benchmarks/checkpoints/blocking_confirmation/mb_1500_blocking_0.1_late_filter_cut_0.1
  name: seed1
  csv: true
  tensorboard: true
  wandb: false
  progress: true
  gif: false
  gif_steps: null
  checkpoint_every: 10
  eval_episodes: 0
curriculum:
  name: none
  threshold: 0.8
  window: 3
  min_frames: 0
  stages: []
