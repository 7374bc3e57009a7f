dofs:
  - {name: x1, search: [0, 1]}
objectives:
  - {name: f, from: "2 *", target: max}
agent: {}

# mode: ask-tell
# expect: 4:25: cannot read the expression '2 *' of objective 'f': the expression ends where a value was expected
