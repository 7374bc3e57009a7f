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
    from: cam.sigmax
    target: max
agent: {}

# expect: 13:11: objective 'flux' takes its value from 'cam.sigmax', but camera 'cam' has no output 'sigmax'; did you mean 'cam.sigma_x'?
