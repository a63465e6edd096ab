# expect: 7:3: hunters: at least 3 hunters required, got 2
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
