# The Mingle world. Every key except kind and num_envs is passed to
# mingle.make_env; any other WorldConfig field can be added with "+env.<field>=...".
defaults:
  - /schema/env/mingle@_here_   # its types and checks (mingle/training/schema.py)
  - _self_
kind: mingle
layout: doors
n_agents: 4
num_envs: 200             # environments simulated side by side
max_steps: null           # null: the layout's own horizon (300 steps = 30 s for doors)
robot: burger
n_rays: 24
lidar_noise_std: 0.0
lidar_dropout: 0.0
safety_filter: true       # the robot's LiDAR speed limit (mingle/world/safety.py), like nav2's
                          # collision monitor; set false to see what the policy alone does
team_reward: false        # true: every robot gets the team's mean reward (one shared objective)
horizon_as_terminal: false   # the horizon is a time limit: truncated, and GAE bootstraps there
reward: {}                # weights of reward terms, e.g. {time: 0.05}
gamma: ${train.gamma}     # the discount the progress term is potential-based for: the learner's
