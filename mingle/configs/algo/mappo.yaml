# MAPPO: decentralised actors, a centralised critic (Yu et al. 2022).
name: mappo
critic: centralised       # centralised | local
critic_input: state       # state: the global "state" plus the robot's own observation;
                          # observations: all robots' observations concatenated
share_actor: true         # one actor for every robot
share_critic: true
depth: 2                  # hidden layers
num_cells: 128            # units per hidden layer
activation: tanh          # tanh | relu | elu
normalise_obs: true       # standardise inputs with statistics from a random rollout
value_norm: true          # MAPPO's running value normalisation of the critic targets
