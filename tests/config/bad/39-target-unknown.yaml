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
objectives:
  - name: flux
    from: cam.flux
    target: maximize
agent: {}

# expect: 14:13: 'target' in objective 'flux' must be one of max, min, not 'maximize'
