# expect: 2:1: missing required key 'hunters'
name: bad
seed: 1
duration: 30.0
dt: 0.05
target:
  pose: [0.0, 0.0, 0.0]
