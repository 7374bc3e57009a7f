beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [-1, 1]
    limits: [-2, 2]
detectors:
  - name: cam
    camera: "T:"
    average: 0
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 11:14: 'average' in detector 'cam' must be at least 1, not 0
