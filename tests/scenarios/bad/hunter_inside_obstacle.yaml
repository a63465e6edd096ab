# expect: 8:19: hunters[1].pose: hunter 2 starts inside obstacles[0] (centre 0.3605551275463989 m away, under radius 0.5 + body 0.18 m): a collision at the start
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
obstacles:
  - {center: [5.2, -5.3], radius: 0.5, detection_radius: 2.5}
