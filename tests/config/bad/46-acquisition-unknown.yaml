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
agent: {acquisition: eii}

# expect: 15:22: 'acquisition' in agent must be one of ei, logei, pi, ucb, em, not 'eii'; did you mean 'ei'?
