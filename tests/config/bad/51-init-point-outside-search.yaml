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
      - {m1: 1.5}

# expect: 18:14: the value 1.5 of m1 in agent.init.at lies outside its search range; move the point inside search: or widen search:
