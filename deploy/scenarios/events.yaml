# Run-time events (docs/MODEL.md section 2, "Events"): at 3 s the edge 1 -> 2 (hunter 2
# receiving from hunter 1) slows from 0.1 s to 1.0 s of delay; at 5 s hunter 3 is cut off
# (every edge to and from it loses every sample sent from then on, while samples already in
# flight still arrive) and at 12 s it is restored to the parameters it had before the cut.
# Hunter 3 starts out of sensing range, so while it is cut it hunts on what it saw or was
# told last and on its own sighting. Exercises event timing in ticks, per-edge parameters
# in force at the send tick, the cut / restore bookkeeping and the `lost` field.
name: events
seed: 21
duration: 60.0
dt: 0.05
clock: realtime

arena:
  min: [-15.0, -15.0]
  max: [15.0, 15.0]

hunters:
  - {id: 1, pose: [-5.0, -3.0, 0.4]}
  - {id: 2, pose: [3.0, -5.0, 1.8]}
  - {id: 3, pose: [6.5, 4.5, -2.5]}
  - {id: 4, pose: [-3.5, 4.5, -0.9]}

target:
  pose: [0.0, 0.5, 0.5]
  behavior: constant_velocity
  speed: 0.1

obstacles:
  - {center: [3.5, 2.5], radius: 0.5, detection_radius: 2.5}

topology:
  delay: 0.1
  decision_delay: 0.05

events:
  - {at: 3.0, edge: {from: 1, to: 2, delay: 1.0}}
  - {at: 5.0, cut: 3}
  - {at: 12.0, restore: 3}

strategy: improved_apf

capture:
  radius: 0.8
  tolerance: 0.15
  hold: 0.5

randomize:
  position_jitter: 1.0
  heading: true
  target_heading: true
