beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [-1, 1]
    limits: [-2, 2]
detectors:
  - name: cam
    pvs: {width: "T:W", height: "T:H"}
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 10:10: the pvs of detector 'cam' has no 'array'; add array: PV, the image waveform (or give camera: PREFIX)
