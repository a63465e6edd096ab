# expect: 9:19: hunters[2].pose: starts 0.223606797749979 m from the target: their bodies overlap (radius 0.18 m each), a collision at the start
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.1, 0.2, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
