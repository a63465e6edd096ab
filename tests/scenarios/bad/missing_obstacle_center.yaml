# expect: 13:5: obstacles[0]: missing required key 'center'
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
  - {radius: 0.5, detection_radius: 2.0}
