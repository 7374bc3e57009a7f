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
agent: {batch: 4, cost_aware: true}

# expect: 15:31: agent.cost_aware works with acquisition ei or logei and batch: 1 only
