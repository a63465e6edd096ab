# expect: 14:9: decision.sets.S[0]: must be finite (.inf is allowed only for c and d), got .inf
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
    S: [.inf, 0, 2, 3]
