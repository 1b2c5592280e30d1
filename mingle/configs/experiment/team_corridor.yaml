# @package _global_
# Where a centralised critic should matter: three robots share one reward (the team's mean),
# so each robot's return depends on where its teammates are and where their goals lie, which
# no robot observes (it sees its nearest neighbour, never anyone's goal). MAPPO's critic reads
# the global state (every robot's position, heading and goal); IPPO's only the robot's own
# observation. Compare: python benchmarks/mappo_vs_ippo.py (algo=mappo against algo=ippo).
env:
  layout: corridor
  n_agents: 3
  num_envs: 100             # x 300 steps = one batch of whole episodes
  team_reward: true
train:
  frames: 1_200_000
  frames_per_batch: 30_000
  minibatch_size: 3_000
  lr: 3.0e-4                # the step size and entropy bonus benchmarks/mappo_vs_ippo.py was measured with
  entropy_coeff: 1.0e-2
