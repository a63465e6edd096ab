# expect: 13:21: events[0].miss: unknown hunter 7 (hunters: 1, 2, 3)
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
events:
  - {at: 5.0, miss: 7}
  - {at: 5.05, kill: 7}
