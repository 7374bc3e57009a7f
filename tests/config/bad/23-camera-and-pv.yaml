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
    pv: "T:I0"
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 11:9: detector 'cam' has both a camera (camera:/pvs:) and pv:; a detector is either a camera or a scalar, so split it into two detectors
