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
    from: cam
    target: max
agent: {}

# expect: 13:11: objective 'flux' takes its value from 'cam', but 'cam' is a camera; name one of its outputs, like cam.flux
