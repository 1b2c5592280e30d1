# clutter: a 4 m x 3 m arena with round obstacles scattered afresh in every episode
# between the start strip (left) and the goal strip (right).
name: clutter
size: [4.0, 3.0]
max_steps: 300
obstacles:
  count: 8
  radius: [0.08, 0.16]   # radii spread evenly over this range (m)
  region: [[-0.9, -1.3], [0.9, 1.3]]
routes:
  - spawn: [[-1.8, -1.3], [-1.2, 1.3]]
    goal: [[1.2, -1.3], [1.8, 1.3]]
