# expect: 13:10: target.speed: must be in [0, max_wheel_speed] = [0, 0.5] (vehicle.max_wheel_speed), got 0.6
name: bad
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
  behavior: constant_velocity
  speed: 0.6
vehicle:
  max_wheel_speed: 0.5
