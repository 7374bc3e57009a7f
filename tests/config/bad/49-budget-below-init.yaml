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
  init: {points: 20}
  stop: {max_evaluations: 10}

# expect: 17:9: agent.stop.max_evaluations (10) is smaller than the 20 initial points; raise max_evaluations or lower agent.init.points
