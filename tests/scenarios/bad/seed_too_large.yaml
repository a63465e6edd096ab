# expect: 3:7: seed: must be an integer in [0, 18446744073709551615], got 18446744073709551616
name: bad
seed: 18446744073709551616
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
