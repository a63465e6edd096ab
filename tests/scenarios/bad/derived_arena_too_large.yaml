# expect: 7:3: hunters: the arena derived from the starts, obstacles and waypoints is [8010, 15] m; each side may be at most 5000 m (every hunter keeps a 3 m search grid of the arena)
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-4000.0, 0.0, 0.0]}
  - {id: 2, pose: [4000.0, 0.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
