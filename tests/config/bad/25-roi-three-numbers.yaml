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
    roi: [0, 0, 10]
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 11:10: 'roi' in detector 'cam' must be [x, y, width, height] in pixels, not a list of 3
