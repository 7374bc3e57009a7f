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
objectivs:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 11:1: unknown key 'objectivs' in the top level; did you mean 'objectives'?
# expect: 1:1: the top level has no 'objectives'; add objectives:
