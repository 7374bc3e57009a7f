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
  labels: {cliped: warn}

# expect: 17:12: unknown key 'cliped' in the labels of validity; did you mean 'clipped'?
