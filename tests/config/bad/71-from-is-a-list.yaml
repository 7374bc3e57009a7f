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
    from: [cam.flux, cam.peak]
    target: max
agent: {}

# expect: 13:11: 'from' in objective 'flux' must be an output name or an expression, not a list
