dofs:
  - name: m2
    motor: "T:m2"
    search: [-1, 1]
    limit: [-2, 2]
