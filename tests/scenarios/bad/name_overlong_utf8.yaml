# expect: 2:7: name: must be printable UTF-8 text; '\xc0\xaf' is not valid UTF-8 (byte \xc0 at offset 0)
name: "À¯"
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
