# expect: 14:18: decision.sets.S[3]: must be in [0, 20000], got 1e300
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
decision:
  sets:
    S: [0, 0, 2, 1e300]
