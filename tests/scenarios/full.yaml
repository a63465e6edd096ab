# SPDX-License-Identifier: Apache-2.0
# A valid scenario that writes every key of docs/SCENARIO.md (the loader's
# round-trip test reads it, and the simulator runs it): four hunters around a target that
# slowly drives a square of waypoints, two obstacles (one drifting), a ring with a
# diagonal, and link events that degrade the network for a while without ending the hunt.
name: full-every-key
seed: 42
duration: 90.0
dt: 0.05
clock: lockstep

arena:
  min: [-14.0, -14.0]
  max: [14.0, 14.0]

hunters:
  - id: 1
    pose: [-7.0, -5.0, 0.5]
  - id: 2
    pose: [6.0, -6.0, 2.3]
  - id: 3
    pose: [7.0, 6.0, -2.4]
  - id: 4
    pose: [-6.0, 7.0, -1.0]

target:
  pose: [0.0, 0.0, 0.0]
  behavior: waypoints
  speed: 0.1
  waypoints: [[2.0, 2.0], [2.0, -2.0], [-2.0, -2.0], [-2.0, 2.0]]

obstacles:
  - center: [-3.5, -2.5]
    radius: 0.5
    detection_radius: 2.0
  - center: [3.5, 3.0]
    radius: 0.6
    detection_radius: 2.5
    velocity: [0.0, -0.02]

topology:
  delay: 0.1
  loss: 0.02
  jitter: 0.01
  decision_delay: 0.05
  links:
    - [1, 2]
    - [2, 3]
    - [3, 4]
    - [4, 1]
    - [1, 3]
  edges:
    - {from: 1, to: 3, delay: 0.3, loss: 0.1}
    - {from: 2, to: 4, jitter: 0.02}

strategy: improved_apf

capture:
  radius: 0.8
  tolerance: 0.15
  hold: 0.5

randomize:
  position_jitter: 0.5
  heading: false
  target_heading: true

noise:
  position: 0.01
  heading: 0.005
  sighting: 0.02
  wheel: 0.005

events:
  - {at: 5.0, edge: {from: 1, to: 2, delay: 0.2, loss: 0.1, jitter: 0.01}}
  - {at: 6.0, all_edges: {delay: 0.15}}
  - {at: 8.0, cut: 3}
  - {at: 9.0, restore: 3}
  - {at: 9.95, miss: 4}
  - {at: 10.0, kill: 4}
  - {at: 12.0, revive: 4}

vehicle:
  wheel_base: 0.23
  radius: 0.18
  max_wheel_speed: 0.7
  max_turn_rate: 3.141592653589793
  sensing_range: 6.0
  line_of_sight: false

controller:
  w_p: 0.8
  w_c: 4.0
  kappa: 4.0
  phi: 0.5
  d_goal: 1.4
  mu: 0.5
  c: 0.5
  delta: 0.1
  k_v: 0.5
  k_eta: 0.3
  vortex: true
  k_vehicle: 0.05
  gap_safe: 0.2
  lookahead: 0.05
  delay_model: neighbour
  predict_target: false

decision:
  sets:
    S: [0, 0, 2, 3]
    M: [2, 3, 8, 10]
    L: [8, 10, .inf, .inf]
  hunt_hold: 0.2
  rules: default
