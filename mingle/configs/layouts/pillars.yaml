# pillars: the open 3 m x 3 m arena with six round pillars scattered afresh every episode.
# Chapter 9's world for perception: a robot must see a pillar to steer round it.
name: pillars
size: [3.0, 3.0]        # width, height (m)
max_steps: 200          # 20 s at 10 Hz
obstacles:
  count: 6
  radius: [0.1, 0.18]   # m, drawn per pillar
  region: [[-1.1, -1.1], [1.1, 1.1]]
routes:
  - spawn: [[-1.3, -1.3], [1.3, 1.3]]
    goal: [[-1.3, -1.3], [1.3, 1.3]]
