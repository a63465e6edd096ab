# expect: 5:5: dt: must be in [0.001, 0.5], got 0.0005
name: bad
seed: 1
duration: 30.0
dt: 0.0005
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
