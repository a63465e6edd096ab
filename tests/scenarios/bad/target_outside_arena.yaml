# expect: 11:9: target.pose: start [0, 12] is outside the arena [-10, -10] to [10, 10]
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 12.0, 0.0]
arena:
  min: [-10.0, -10.0]
  max: [10.0, 10.0]
