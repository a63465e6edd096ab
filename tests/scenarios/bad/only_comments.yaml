# expect: 1:1: empty scenario (no YAML document)
# nothing but a comment
