# expect: 13:57: obstacles[0].detection_radius: must be in (0, 1000], got 1e300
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
  - {center: [3.0, 3.0], radius: 0.5, detection_radius: 1e300}
