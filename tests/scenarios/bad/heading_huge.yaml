# expect: 9:30: hunters[2].pose[2]: must be in [-100, 100], got 1e9
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 1e9]}
target:
  pose: [0.0, 0.0, 0.0]
