dofs:
  - {name: m1, motor: "T:shared", search: [-1, 1], limits: [-2, 2]}
