# A directed chain 1 -> 2 -> 3 -> 4 (i receives from i-1 only): no hunter may receive a
# sample from a non-neighbour (checked from the processes' DDS-level counters).
name: chain
seed: 7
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
  behavior: constant_velocity
  speed: 0.05
topology:
  links: []
  edges:
    - {from: 1, to: 2}
    - {from: 2, to: 3}
    - {from: 3, to: 4}
