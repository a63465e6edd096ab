# A target that starts out of sight: four hunters in the corners of a 24 m arena, the
# target static near its middle, more than 6 m (the sensing range) from every hunter, behind
# scattered obstacles. The cooperative search (docs/MODEL.md section 4.1) sweeps one strip
# per hunter and shares what each has seen over a lossy, jittery ring, so the coverage
# bitmaps cross the delayed topology out of order. Hunter 2, whose strip holds the target,
# is lost at 1 s: the others take its strip over once theirs are swept, going where the
# shared coverage says nobody has looked. The safety filter (section 4.6) keeps every
# clearance.
name: search-far
seed: 5
duration: 120.0
dt: 0.05
clock: realtime

arena:
  min: [0.0, 0.0]
  max: [24.0, 24.0]

hunters:
  - {id: 1, pose: [1.5, 1.5, 0.8]}
  - {id: 2, pose: [22.5, 1.5, 2.4]}
  - {id: 3, pose: [22.5, 22.5, -2.4]}
  - {id: 4, pose: [1.5, 22.5, -0.8]}

target:
  pose: [14.0, 10.0, 0.0]
  behavior: static

obstacles:
  - {center: [6.0, 8.0], radius: 0.6, detection_radius: 2.5}
  - {center: [17.0, 6.0], radius: 0.5, detection_radius: 2.5}
  - {center: [11.0, 15.0], radius: 0.7, detection_radius: 2.5}
  - {center: [19.0, 17.0], radius: 0.5, detection_radius: 2.5}
  - {center: [12.0, 4.0], radius: 0.4, detection_radius: 2.5}

topology:
  delay: 0.2
  loss: 0.2
  jitter: 0.1
  decision_delay: 0.05

events:
  - {at: 1.0, kill: 2}

strategy: improved_apf

capture:
  radius: 0.8
  tolerance: 0.15
  hold: 0.5

randomize:
  position_jitter: 1.0
  heading: true
  target_heading: true
