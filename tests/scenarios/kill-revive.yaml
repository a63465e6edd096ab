# paper-5.2 with hunter 3 killed at 2 s and revived at 6 s (docs/MODEL.md section 2,
# Events). Under `corral launch` the world has the launcher SIGKILL `corral vehicle --id
# 3` at the kill's tick and start a fresh one (empty memory) at the revive's; the run
# must still equal the oracle's bit for bit (test fault_kill_revive_lockstep_equals_oracle).
name: kill-revive
seed: 1
duration: 60.0
dt: 0.05
clock: lockstep

arena:
  min: [-15.0, -15.0]
  max: [15.0, 15.0]

hunters:
  - {id: 1, pose: [-7.5, -5.0, 0.3]}
  - {id: 2, pose: [2.5, -7.5, 1.2]}
  - {id: 3, pose: [10.0, 10.0, -2.0]}
  - {id: 4, pose: [-3.0, 4.0, -0.5]}

target:
  pose: [0.0, 2.0, 1.5707963267948966]
  behavior: constant_velocity
  speed: 0.1

obstacles:
  - {center: [-1.0, -1.0], radius: 0.5, detection_radius: 2.5}
  - {center: [7.0, 7.0], radius: 0.5, detection_radius: 2.5}

topology:
  delay: 0.1
  decision_delay: 0.05

events:
  - {at: 2.0, kill: 3}
  - {at: 6.0, revive: 3}

strategy: improved_apf

capture:
  radius: 0.8
  tolerance: 0.15
  hold: 0.5
