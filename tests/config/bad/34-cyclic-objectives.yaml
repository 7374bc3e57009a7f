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
  - {name: a, from: b * 2, target: max}
  - {name: b, from: a + 1, target: min}
agent: {}

# expect: 15:21: objective 'a' depends on itself (a -> b -> a); take one of them from a detector instead of another objective
