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
agent: {raw_candidates: 4, acquisition_restarts: 8}

# expect: 15:50: agent.acquisition_restarts (8) must not exceed agent.raw_candidates (4)
