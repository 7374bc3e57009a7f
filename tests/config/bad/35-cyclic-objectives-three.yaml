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
  - {name: a, from: "log(b)", target: max}
  - {name: b, from: "c - flux", target: min}
  - {name: c, from: "2 * a", target: min}
agent: {}

# expect: 15:21: objective 'a' depends on itself (a -> b -> c -> a); take one of them from a detector instead of another objective
