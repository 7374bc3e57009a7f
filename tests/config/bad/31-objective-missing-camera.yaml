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
    from: cam2.flux
    target: max
agent: {}

# expect: 13:11: objective 'flux' takes its value from 'cam2.flux', but no camera detector 'cam2' is defined; did you mean 'cam.flux'?
