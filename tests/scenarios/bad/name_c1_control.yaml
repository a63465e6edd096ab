# expect: 2:7: name: must be printable UTF-8 text; 'a\xc2\x85b' holds a control character (U+0085 at offset 1)
name: "a\u0085b"
seed: 1
duration: 30.0
dt: 0.05
hunters:
  - {id: 1, pose: [-5.0, -5.0, 0.0]}
  - {id: 2, pose: [5.0, -5.0, 0.0]}
  - {id: 3, pose: [0.0, 5.0, 0.0]}
target:
  pose: [0.0, 0.0, 0.0]
