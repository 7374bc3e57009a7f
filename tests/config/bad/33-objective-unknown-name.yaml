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
    from: cam.flux / io
    target: max
agent: {}

# expect: 14:22: objective 'flux' takes its value from 'io', but 'io' is neither a detector nor another objective; did you mean 'i0'?
