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
  - {name: i0, pv: "T:I0"}
objectives:
  - name: flux
    from: i0.flux
    target: max
agent: {}

# expect: 14:11: objective 'flux' takes its value from 'i0.flux', but 'i0' is a scalar detector with one value; write i0 without .flux
