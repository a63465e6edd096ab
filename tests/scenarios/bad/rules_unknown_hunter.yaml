# expect: 13:15: decision.rules_text: line 1, column 12 of the rule table: hunter 5 does not exist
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
decision:
  rules_text: "1 is S and 5 is M -> hunt"
