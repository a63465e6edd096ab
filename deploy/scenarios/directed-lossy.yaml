# Directed, lossy topology: no undirected links (`links: []`); the hunters talk only around
# the directed cycle 1 -> 2 -> 3 -> 4 -> 1 (an edge `from: j, to: i` means i receives from
# j), every edge with delay 0.2 s, loss 0.2 and up to 0.15 s of seeded jitter, so samples
# arrive late, out of order or not at all. Exercises consensus (docs/MODEL.md section 4.3) on a
# directed graph that the paper's Eq 13 does not cover, and target sightings relayed one
# way round the team. One obstacle lies between hunter 1 and the target.
name: directed-lossy
seed: 3
duration: 60.0
dt: 0.05
clock: realtime

arena:
  min: [-15.0, -15.0]
  max: [15.0, 15.0]

hunters:
  - {id: 1, pose: [-5.0, -3.5, 0.5]}
  - {id: 2, pose: [3.0, -5.0, 1.8]}
  - {id: 3, pose: [5.0, 4.0, -2.5]}
  - {id: 4, pose: [-3.5, 4.5, -1.0]}

target:
  pose: [0.0, 0.5, 0.8]
  behavior: constant_velocity
  speed: 0.1

obstacles:
  - {center: [-2.5, -1.5], radius: 0.5, detection_radius: 2.5}

topology:
  delay: 0.2
  loss: 0.2
  jitter: 0.15
  decision_delay: 0.05
  links: []
  edges:
    - {from: 1, to: 2}
    - {from: 2, to: 3}
    - {from: 3, to: 4}
    - {from: 4, to: 1}

strategy: improved_apf

capture:
  radius: 0.8
  tolerance: 0.15
  hold: 0.5

randomize:
  position_jitter: 1.0
  heading: true
  target_heading: true
