beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [1, -1]
    limits: [-2, 2]
detectors:
  - name: cam
    camera: "T:"
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 6:13: 'search' in dof 'm1' is [1, -1], but its low end must be below its high end; swap or fix the numbers
