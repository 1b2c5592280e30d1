# intersection: one 0.6 m gap in a dividing wall that every robot must use, half of
# them going right and half going left, so they meet head-on in the bottleneck.
name: intersection
size: [4.0, 2.5]
max_steps: 300
walls:
  - [[0.0, -1.25], [0.0, -0.3]]
  - [[0.0, 0.3], [0.0, 1.25]]
routes:                  # robot i follows route i % len(routes)
  - spawn: [[-1.8, -1.05], [-0.6, 1.05]]
    goal: [[0.6, -1.05], [1.8, 1.05]]
  - spawn: [[0.6, -1.05], [1.8, 1.05]]
    goal: [[-1.8, -1.05], [-0.6, 1.05]]
