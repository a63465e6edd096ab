# expect: 7:19: hunters[0].pose: start [-5, -5] is outside the arena [-4, -10] to [10, 10]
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
arena:
  min: [-4.0, -10.0]
  max: [10.0, 10.0]
