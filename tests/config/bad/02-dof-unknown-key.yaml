beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    serach: [-1, 1]
    limits: [-2, 2]
detectors:
  - name: cam
    camera: "T:"
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 6:5: unknown key 'serach' in dof 'm1'; did you mean 'search'?
# expect: 4:5: dof 'm1' has no 'search'; add search: [low, high]
