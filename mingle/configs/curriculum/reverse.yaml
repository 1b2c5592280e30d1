# @package _global_
# A reverse curriculum (Florensa et al., 2017) for a sparse reward: the robots start near
# their goals, where a random policy arrives by chance and the goal bonus teaches, and the
# starts move away as the team succeeds, to the layout's own start regions (start_distance
# null). Every stage is the same world otherwise; `benchmarks/reverse_curriculum.py` compares
# it with training on the full task from the first frame, at equal frames.
curriculum:
  name: reverse
  threshold: 0.5           # move on once half the episodes succeed
  window: 3                # iterations in the rolling average
  min_frames: 60_000       # dwell: 2 batches of 30k on a stage before it can be left
  stages:
    - {name: near, start_distance: [0.2, 0.5]}
    - {name: middle, start_distance: [0.5, 1.0]}
    - {name: far, start_distance: [1.0, 1.8]}
    - {name: full, start_distance: null}
