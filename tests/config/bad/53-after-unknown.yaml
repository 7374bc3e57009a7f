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
agent: {after: home}

# expect: 15:16: 'after' in agent must be one of best, start, stay, not 'home'
