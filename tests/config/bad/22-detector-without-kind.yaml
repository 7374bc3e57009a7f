beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [-1, 1]
    limits: [-2, 2]
detectors:
  - name: cam
    roi: [0, 0, 10, 10]
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 9:5: detector 'cam' is neither a camera nor a scalar detector; add camera: PREFIX
# expect: 13:11: objective 'flux' takes its value from 'cam.flux', but no camera detector 'cam' is defined; define a detector under detectors:
