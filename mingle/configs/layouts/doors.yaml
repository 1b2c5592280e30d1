# doors: two 2 m x 2.5 m rooms divided by a wall with two 0.6 m sliding doors.
# Each door opens and closes on its own schedule: a period drawn per environment from
# `period` (s), open for `open_fraction` of it, with a random phase.
name: doors
size: [4.0, 2.5]
max_steps: 300
walls:
  - [[0.0, -1.25], [0.0, 1.25]]
doors:                   # `at`: distance (m) from the wall's first end to the door's centre
  - {wall: 0, at: 0.6, width: 0.6, period: [6.0, 10.0], open_fraction: 0.5}
  - {wall: 0, at: 1.9, width: 0.6, period: [6.0, 10.0], open_fraction: 0.5}
routes:
  - spawn: [[-1.8, -1.05], [-0.5, 1.05]]
    goal: [[0.5, -1.05], [1.8, 1.05]]
