# Target right beside an obstacle: the paper's case 2 (section 3, "an obstacle exists near
# the target point ... the target will become unreachable"). The target creeps east at
# 0.05 m/s along y = 1.6, passing the obstacle (centre (0, 0), radius 0.5) at 1.6 m
# centre to centre, 0.92 m body to surface, and is right beside it when the team closes.
# Exercises the thresholded attraction and shifted repulsion (docs/MODEL.md section 4.2, 4.4)
# next to the goal, and the slot offset search of section 3: with four slots 90 degrees
# apart, the slot facing the obstacle must be turned away from it. The geometry is the
# point, so the batch jitter is 0.25 m (not 1 m) and the target's heading is not
# randomized. With a static target 1.6 m from the centre and +-1 m jitter the target often
# starts within about 1.5 m of the centre, where no offset clears all four slots, and
# about a fifth of the trials then never capture (docs/MODEL-CHOICES.md, Scenarios).
name: target-by-obstacle
seed: 5
duration: 60.0
dt: 0.05
clock: realtime

arena:
  min: [-12.0, -12.0]
  max: [12.0, 12.0]

hunters:
  - {id: 1, pose: [-4.5, -2.0, 0.6]}
  - {id: 2, pose: [2.5, -3.5, 2.2]}
  - {id: 3, pose: [4.0, 4.5, -2.4]}
  - {id: 4, pose: [-3.5, 5.5, -0.8]}

target:
  pose: [-0.6, 1.6, 0.0]
  behavior: constant_velocity
  speed: 0.05

obstacles:
  - {center: [0.0, 0.0], radius: 0.5, detection_radius: 2.5}

topology:
  delay: 0.1
  decision_delay: 0.05

strategy: improved_apf

capture:
  radius: 0.8
  tolerance: 0.15
  hold: 0.5

randomize:
  position_jitter: 0.25
  heading: true
  target_heading: false
