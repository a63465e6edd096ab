# expect: 15:7: topology.edges[1]: duplicate edge 1 -> 2 (first at line 14)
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
    - {from: 1, to: 2, delay: 0.2}
    - {from: 1, to: 2, loss: 0.1}
