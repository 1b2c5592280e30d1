# my_gate: a wall with one 0.7 m gap, and a barrier sliding up and down just behind it, so a
# robot through the gap may find its way blocked. Rename it, change it, and say in your report
# what makes it hard. Every field is explained in mingle/world/layouts.py; the shipped layouts
# in mingle/configs/layouts/ are more examples. Lengths in metres, times in seconds.
name: my_gate
size: [3.5, 2.0]           # the arena, centred on the origin; its boundary walls are added
max_steps: 300             # episode horizon in steps of 0.1 s (30 s)
walls:                     # segments [[x0, y0], [x1, y1]]
  - [[-0.3, -1.0], [-0.3, -0.35]]
  - [[-0.3, 0.35], [-0.3, 1.0]]
barriers:                  # slides along `axis` by amplitude * sin(2 pi t / period + phase)
  - {segment: [[0.5, -0.35], [0.5, 0.35]], axis: [0.0, 1.0], amplitude: 0.5, period: [6.0, 10.0]}
# doors:                   # a sliding door cut into wall 0, `at` metres from its first end
#   - {wall: 0, at: 0.3, width: 0.5, period: [6.0, 10.0], open_fraction: 0.5}
# obstacles: {count: 2, radius: [0.08, 0.12], region: [[-0.15, -0.85], [0.3, 0.85]]}
routes:                    # robot i starts in routes[i % len(routes)].spawn, its goal is drawn in .goal
  - spawn: [[-1.6, -0.85], [-0.8, 0.85]]
    goal: [[0.9, -0.85], [1.6, 0.85]]
