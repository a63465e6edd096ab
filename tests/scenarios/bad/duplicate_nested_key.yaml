# expect: 15:3: duplicate key 'kappa' in controller (first at line 13)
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
controller:
  kappa: 4.0
  phi: 0.5
  kappa: 5.0
