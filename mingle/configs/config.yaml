# The default experiment: MAPPO, 4 robots, the doors world. Compose with
# mingle.config(["env.layout=intersection", "algo=ippo"]) or
# python -m mingle train env.layout=intersection algo=ippo train.frames=300000 seed=3
defaults:
  - schema                # the typed parts and what each key allows: mingle/training/schema.py
  - env: mingle
  - algo: mappo
  - _self_
  - curriculum: none      # curriculum=default: stages from easy to hard (mingle/curriculum.py); last,
                          # so that a curriculum's own settings (batch size, critic) win

seed: 0
device: cpu            # "cuda" where available; everything else follows it

train:
  frames: 4_200_000        # environment steps (team frames) in total
  init: null               # a checkpoint to start from (its actor, critic and input statistics)
  init_critic: true        # false: take only the actor from train.init (e.g. a new kind of critic)
  frames_per_batch: 60_000 # one PPO iteration: num_envs x max_steps = 200 x 300
  epochs: 5                # passes over each batch
  minibatch_size: 1_500    # frames per gradient step: 10,000 steps in 3M frames (learning_per_frame_confirm.py)
  lr: 2.0e-3               # benchmarks/tuning_doors.py: 3e-4 moved the policy too little per batch
  lr_final: null           # a number: lr falls linearly to it over train.frames (null: constant)
  max_grad_norm: 1.0
  gamma: 0.99
  lmbda: 0.95              # GAE lambda
  clip_epsilon: 0.2
  entropy_coeff: 3.0e-3     # with lr 2e-3 (tuning_doors.py); the MAPPO paper's 1e-2 kept the mode idle
  entropy_final: null      # a number: the entropy bonus falls linearly to it over train.frames (null: constant)
  critic_coeff: 1.0
  critic_loss: l2           # l2 | smooth_l1 | l1
  penalty_warmup: 0.0       # share of training over which collision/proximity weights ramp up
  penalty_start: 1.0        # their multiplier at the start of the ramp
  price_from: 0.0           # share of training before which the safety filter's prices (PRICES) are off
  normalize_advantage: true  # standardise advantages over the batch (not across robots)

log:
  dir: runs                # run folders go to <dir>/<name>
  name: null               # default: <layout or scenario>-<algo>-seed<seed>-<time>
  csv: true
  tensorboard: true
  wandb: false             # offline W&B run (needs `pip install wandb`)
  progress: true           # tqdm bar
  gif: true                # a GIF of the final policy
  gif_steps: null          # default: one episode
  checkpoint_every: 10     # iterations between checkpoints (the final one is always written)
  eval_episodes: 0         # > 0: the final policy on this many unseen episodes (seeds from 10,000), to evaluation.json

# Only `python -m mingle train --multirun ...` reads this: where Hydra's sweeps go.
hydra:
  sweep:
    dir: runs/sweeps/${now:%Y%m%d-%H%M%S}
    subdir: job${hydra.job.num}   # each job's overrides are in its config.yaml and .hydra/
  run:
    dir: runs/hydra/${now:%Y%m%d-%H%M%S}
  job:
    chdir: false
