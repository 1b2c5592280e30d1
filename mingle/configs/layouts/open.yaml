# open: an obstacle-free 3 m x 3 m arena; starts and goals anywhere.
# The warm-up world: nothing to get stuck on except each other.
name: open
size: [3.0, 3.0]        # width, height (m); the arena is centred on the origin
max_steps: 200          # 20 s at 10 Hz
routes:
  - spawn: [[-1.3, -1.3], [1.3, 1.3]]   # rectangle [[x_min, y_min], [x_max, y_max]] (m)
    goal: [[-1.3, -1.3], [1.3, 1.3]]
