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
agent:
  stop: {plateau: {tolerance: 0.1}}

# expect: 16:19: agent.stop.plateau has no 'batches'; add batches: N
