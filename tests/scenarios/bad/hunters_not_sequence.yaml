# expect: 6:10: hunters: must be a sequence of hunters, got a mapping
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters: {id: 1, pose: [0, 0, 0]}
target:
  pose: [0.0, 0.0, 0.0]
