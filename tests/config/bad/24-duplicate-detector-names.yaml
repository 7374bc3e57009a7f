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
  - {name: cam, pv: "T:I0"}
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 11:12: detector name 'cam' is used twice (first at 24-duplicate-detector-names.yaml:9:11); give each detector its own name
