# expect: 9:10: hunters[2].id: must be in [1, 1000000], got 1000001
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 1000001, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
