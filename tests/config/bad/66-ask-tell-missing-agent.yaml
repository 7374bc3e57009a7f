dofs:
  - {name: x1, search: [0, 1]}
objectives:
  - {name: f, target: max}

# mode: ask-tell
# expect: 1:1: the top level has no 'agent'; add agent:
