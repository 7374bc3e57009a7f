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
  init:
    at:
      - {m2: 0.5}

# expect: 18:10: 'm2' in a point of agent.init.at is not an active dof; did you mean 'm1'?
# expect: 18:9: a point of agent.init.at gives no value for dof 'm1'; give every active dof a value
