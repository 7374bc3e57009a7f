beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [-1, 1]
detectors:
  - name: cam
    camera: "T:"
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 4:5: dof 'm1' has no 'limits'; add limits: [low, high], the hard limits no move may exceed
