beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [-1, 0, 1]
    limits: [-2, 2]
detectors:
  - name: cam
    camera: "T:"
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 6:13: 'search' in dof 'm1' must be a list of two numbers [low, high], not a list of 3
