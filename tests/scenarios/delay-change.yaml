# The ring with 0.1 s delays (2 ticks); at t = 3 s the edge 1 -> 2 goes to 0.3 s (6 ticks):
# the sample age hunter 2 sees from hunter 1 must be 2 ticks before and 6 after.
name: delay-change
seed: 3
duration: 60.0
dt: 0.05
clock: lockstep
hunters:
  - {id: 1, pose: [-4.0, -3.0, 0.0]}
  - {id: 2, pose: [3.0, -4.0, 1.5]}
  - {id: 3, pose: [4.0, 3.0, 3.0]}
  - {id: 4, pose: [-3.0, 4.0, -1.5]}
target:
  pose: [0.0, 0.0, 0.0]
  behavior: static
events:
  - {at: 3.0, edge: {from: 1, to: 2, delay: 0.3}}
