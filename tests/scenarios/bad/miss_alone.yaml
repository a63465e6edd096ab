# expect: 13:21: events[0].miss: hunter 2 misses tick 100, so a kill of it must follow at tick 101 (a miss records a hunter lost during a tick; it is never alone)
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
  - {at: 5.0, miss: 2}
  - {at: 5.1, kill: 3}
