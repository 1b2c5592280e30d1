# Any VMAS built-in scenario, for comparisons with the reference tutorial.
# Extra scenario arguments: "+env.<name>=<value>".
defaults:
  - /schema/env/vmas@_here_   # its types and checks (mingle/training/schema.py)
  - _self_
kind: vmas
scenario: navigation
n_agents: 3
num_envs: 60
max_steps: 100
horizon_as_terminal: false   # the horizon is a time limit: truncated, and GAE bootstraps there
