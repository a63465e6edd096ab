# expect: 13:53: obstacles[0].detection_radius: must be >= radius (1), got 0.5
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
  - {center: [3, 3], radius: 1.0, detection_radius: 0.5}
