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
agent: {}

# expect: 12:5: objective 'flux' has no 'target'; add target: max, target: min or target: [low, high]
