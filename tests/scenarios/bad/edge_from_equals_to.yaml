# expect: 14:7: topology.edges[0]: from and to are the same hunter 2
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
  edges:
    - {from: 2, to: 2, delay: 0.3}
