beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [-3, 1]
    limits: [-2, 2]
detectors:
  - name: cam
    camera: "T:"
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 6:13: search [-3, 1] of dof 'm1' reaches outside its limits [-2, 2]; narrow search: or widen limits:
