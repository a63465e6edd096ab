# expect: 7:10: hunters[0].id: must be in [1, 1000000], got 0
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 0, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
