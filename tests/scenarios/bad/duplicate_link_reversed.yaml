# expect: 13:27: topology.links[2]: duplicate link 2-1 (first at line 13)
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
topology:
  links: [[1, 2], [2, 3], [2, 1]]
