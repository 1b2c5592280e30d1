# @package _global_
# The reverse curriculum with smaller steps and a lower bar: the pilot of `reverse` (seeds 100
# and 101) passed its first two stages in 240k frames and then stayed below its threshold on
# starts 1.0-1.8 m away, never reaching the full task (1.9-3.6 m through the corridor's gap).
curriculum:
  name: reverse_gentle
  threshold: 0.4           # move on once two episodes in five succeed
  window: 3                # iterations in the rolling average
  min_frames: 60_000       # dwell: 2 batches of 30k on a stage before it can be left
  stages:
    - {name: near, start_distance: [0.2, 0.5]}
    - {name: middle, start_distance: [0.5, 1.0]}
    - {name: far, start_distance: [1.0, 1.6]}
    - {name: farther, start_distance: [1.6, 2.4]}
    - {name: full, start_distance: null}
