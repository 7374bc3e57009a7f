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
    dark: no-such-dark.tiff
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 11:11: dark frame 'no-such-dark.tiff' of detector 'cam' is not a file (looked for
