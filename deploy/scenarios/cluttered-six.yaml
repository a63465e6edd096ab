# Six hunters in a cluttered field: seven static obstacles of different sizes. Four of
# them (radius 0.4-0.6 m, about 4 m from the target) lie straight across the way in of
# hunters 1, 3, 5 and 6, so those must go round one (variable safety distance and vortex,
# docs/MODEL.md section 4.4); the other three stand further out. The hunters start 6.5 m from
# the target, just beyond the 6 m sensing range, so the run opens with a short search.
# Six slots 60 degrees apart on the 0.8 m ring (0.8 m between neighbours) also exercise
# the vehicle-vehicle repulsion. Default topology: the undirected ring 1-2-3-4-5-6-1.
name: cluttered-six
seed: 11
duration: 60.0
dt: 0.05
clock: realtime

arena:
  min: [-15.0, -15.0]
  max: [15.0, 15.0]

hunters:
  - {id: 1, pose: [6.5, 0.6, -2.7]}
  - {id: 2, pose: [3.1, 5.7, -2.5]}
  - {id: 3, pose: [-3.1, 5.7, -0.7]}
  - {id: 4, pose: [-6.5, -0.2, -0.4]}
  - {id: 5, pose: [-3.4, -5.5, 1.4]}
  - {id: 6, pose: [3.4, -5.5, 1.7]}

target:
  pose: [0.0, 0.0, 1.5707963267948966]
  behavior: constant_velocity
  speed: 0.1

obstacles:
  - {center: [4.0, 0.3], radius: 0.5, detection_radius: 2.5}
  - {center: [-1.9, 3.5], radius: 0.4, detection_radius: 2.5}
  - {center: [-2.2, -3.6], radius: 0.6, detection_radius: 2.5}
  - {center: [2.1, -3.4], radius: 0.5, detection_radius: 2.5}
  - {center: [7.0, 5.0], radius: 0.8, detection_radius: 3.0}
  - {center: [-6.5, -4.5], radius: 0.7, detection_radius: 3.0}
  - {center: [0.0, 8.0], radius: 0.5, detection_radius: 2.5}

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
