# barrier: a 1 m barrier slides up and down the middle of a 4 m x 2.5 m arena,
# sweeping across the robots' way from left to right.
name: barrier
size: [4.0, 2.5]
max_steps: 300
barriers:                # a segment that moves along `axis` by amplitude * sin(2 pi t / period + phase)
  - {segment: [[0.0, -0.5], [0.0, 0.5]], axis: [0.0, 1.0], amplitude: 0.7, period: [6.0, 10.0]}
routes:
  - spawn: [[-1.8, -1.05], [-0.6, 1.05]]
    goal: [[0.6, -1.05], [1.8, 1.05]]
