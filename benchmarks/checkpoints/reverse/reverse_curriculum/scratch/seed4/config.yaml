env:
  kind: mingle
  layout: corridor
  n_agents: 2
  num_envs: 100
  max_steps: null
  robot: burger
  n_rays: 24
  lidar_noise_std: 0.0
  lidar_dropout: 0.0
  safety_filter: true
  team_reward: false
  horizon_as_terminal: false
  reward:
    progress: 0.0
    distance: 0.0
    time: 0.0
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
seed: 4
device: cpu
train:
  frames: 1200000
  init: null
  init_critic: true
  frames_per_batch: 30000
  epochs: 5
  minibatch_size: 3000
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
  normalize_advantage: true
log:
  dir: /work/main/benchmarks/checkpoints/reverse/reverse_curriculum/scratch
  name: seed4
  csv: true
  tensorboard: false
  wandb: false
  progress: false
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
