# Evasive target (docs/MODEL.md section 2, "evasive"): the target flees the hunters it
# senses and keeps off the arena walls, at 0.3 m/s, well below the hunters' 0.7 m/s. The
# four hunters all start on its south-west side, so it runs north-east across the open
# arena and the team must overtake it and close the ring while it pushes at the gaps
# between them. Exercises the hunt against a target that reacts to the team (its motion
# depends on the hunters' positions), the target's estimated velocity feeding the
# consensus law (4.3), and the evasive behaviour itself. No obstacles.
name: evasive
seed: 7
duration: 60.0
dt: 0.05
clock: realtime

arena:
  min: [-12.0, -12.0]
  max: [12.0, 12.0]

hunters:
  - {id: 1, pose: [-4.5, -1.0, 0.5]}
  - {id: 2, pose: [-1.0, -4.5, 2.0]}
  - {id: 3, pose: [-3.8, -3.8, -2.5]}
  - {id: 4, pose: [-4.5, 2.5, -1.0]}

target:
  pose: [0.0, 0.0, 0.0]
  behavior: evasive
  speed: 0.3

topology:
  delay: 0.1
  decision_delay: 0.05

strategy: improved_apf

capture:
  radius: 0.8
  tolerance: 0.15
  hold: 0.5

randomize:
  position_jitter: 1.0
  heading: true
  target_heading: true
