# The capstone run: Hydra overrides of the kit's configuration (mingle/configs/config.yaml),
# the same strings `python -m mingle train` takes. train.py applies these first and then
# those on its own command line, so the later ones win:
#   python train.py seed=1 arm=baseline env.reward.smooth=0
overrides:
  - env.layout=my_gate                                     # registered from my_layout.yaml by train.py
  - env.n_agents=3
  - env.num_envs=100
  - "+env.reward_terms={smooth: 'my_terms:smooth_turning'}"  # your term, by import path
  - "+env.reward={smooth: 0.05}"                           # its weight; built-in terms keep theirs
  - train.frames=1500000                                   # time a short run first: progress.csv logs seconds
  - train.frames_per_batch=30000                           # num_envs x max_steps: 100 x 300
  - train.minibatch_size=3000
  - log.dir=runs/capstone
  - +arm=shaped                                            # a label: `python -m mingle aggregate --by arm`
  # - curriculum=default                                   # or stages of your own: see mingle/curriculum.py
  # - algo=ippo                                            # the other algorithm
