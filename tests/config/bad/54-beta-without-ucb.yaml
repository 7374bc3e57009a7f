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
agent: {beta: 2}

# expect: 15:15: 'beta' in agent applies to acquisition: ucb only; remove it or set acquisition: ucb
