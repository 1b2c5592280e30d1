# IPPO: every robot's critic sees only its own observation (de Witt et al. 2020).
defaults:
  - mappo
  - _self_
name: ippo
critic: local
