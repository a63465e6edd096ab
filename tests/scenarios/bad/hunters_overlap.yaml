# expect: 8:19: hunters[1].pose: starts 0.22360679774997896 m from hunter 1: their bodies overlap (radius 0.18 m each), a collision at the start
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [-4.8, -5.1, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
