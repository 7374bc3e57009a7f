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
agent: {}
validity:
  labels: {clipped: drop}

# expect: 17:21: 'clipped' in the labels of validity must be one of invalid, warn, ignore, not 'drop'
