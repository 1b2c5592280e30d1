# corridor: two 1.5 m x 2 m rooms joined by a 1 m long, 0.6 m wide corridor
# (about 2.9 robot diameters). Robots start in the left room, goals lie in the right one.
name: corridor
size: [4.0, 2.0]
max_steps: 300
walls:                   # segments [[x0, y0], [x1, y1]] (m); the outer boundary is added
  - [[-0.5, -1.0], [-0.5, -0.3]]
  - [[-0.5, 0.3], [-0.5, 1.0]]
  - [[0.5, -1.0], [0.5, -0.3]]
  - [[0.5, 0.3], [0.5, 1.0]]
  - [[-0.5, -0.3], [0.5, -0.3]]
  - [[-0.5, 0.3], [0.5, 0.3]]
routes:
  - spawn: [[-1.8, -0.8], [-0.8, 0.8]]
    goal: [[0.8, -0.8], [1.8, 0.8]]
