# doors_clutter: the doors world with round obstacles in front of the doors, the hardest
# stage of both curricula. The start strip is narrower than in `doors` to leave room
# for the obstacles, which are scattered afresh in every episode.
name: doors_clutter
size: [4.0, 2.5]
max_steps: 450          # 45 s: six robots queue through two doors
walls:
  - [[0.0, -1.25], [0.0, 1.25]]
doors:
  - {wall: 0, at: 0.6, width: 0.6, period: [6.0, 10.0], open_fraction: 0.5}
  - {wall: 0, at: 1.9, width: 0.6, period: [6.0, 10.0], open_fraction: 0.5}
obstacles:
  count: 2
  radius: [0.08, 0.12]
  region: [[-1.05, -1.05], [-0.3, 1.05]]
routes:
  - spawn: [[-1.9, -1.05], [-1.2, 1.05]]
    goal: [[0.5, -1.05], [1.8, 1.05]]
