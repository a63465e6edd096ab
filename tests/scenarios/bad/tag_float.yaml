# expect: 5:5: dt: must be a number, got '0.05' tagged !!float (corral reads no YAML tags: write the value plainly)
name: bad
seed: 1
duration: 30.0
dt: !!float 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
