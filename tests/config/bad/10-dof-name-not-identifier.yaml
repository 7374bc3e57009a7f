beamline: t
prefix: "T:"
dofs:
  - name: "m 1"
    motor: "T:m1"
    search: [-1, 1]
    limits: [-2, 2]
detectors:
  - name: cam
    camera: "T:"
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 4:11: dof name 'm 1' must be letters, digits and _ and start with a letter
