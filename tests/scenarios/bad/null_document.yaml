# expect: 2:1: a scenario must be a mapping of keys, got null
~
