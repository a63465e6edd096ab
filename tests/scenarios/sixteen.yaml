# 16 hunters around a slow target: the live viewer's frame-rate test (tests/browser).
# Capture radius 2 m so that 16 bodies fit on the ring (0.79 m apart).
name: sixteen-hunters
seed: 3
duration: 60.0
dt: 0.05
clock: lockstep
hunters:
  - {id: 1, pose: [4.975, 0.499, 3.242]}
  - {id: 2, pose: [4.670, 2.507, 3.634]}
  - {id: 3, pose: [3.545, 4.335, 4.027]}
  - {id: 4, pose: [1.443, 4.787, 4.420]}
  - {id: 5, pose: [-0.529, 5.274, 4.812]}
  - {id: 6, pose: [-2.649, 4.934, 5.205]}
  - {id: 7, pose: [-3.871, 3.165, 5.598]}
  - {id: 8, pose: [-5.075, 1.529, 5.990]}
  - {id: 9, pose: [-5.572, -0.559, 6.383]}
  - {id: 10, pose: [-4.405, -2.365, 6.776]}
  - {id: 11, pose: [-3.355, -4.103, 7.169]}
  - {id: 12, pose: [-1.616, -5.362, 7.561]}
  - {id: 13, pose: [0.499, -4.975, 7.954]}
  - {id: 14, pose: [2.507, -4.670, 8.347]}
  - {id: 15, pose: [4.335, -3.545, 8.739]}
  - {id: 16, pose: [4.787, -1.443, 9.132]}
target:
  pose: [0.0, 0.0, 0.0]
  behavior: constant_velocity
  speed: 0.05
obstacles:
  - {center: [3.0, 3.5], radius: 0.4, detection_radius: 2.0}
capture:
  radius: 2.0
  tolerance: 0.3
  hold: 0.5
