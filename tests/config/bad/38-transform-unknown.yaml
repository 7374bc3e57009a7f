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
    target: max
    transform: log10
agent: {}

# expect: 15:16: 'transform' in objective 'flux' must be one of none, log, not 'log10'
