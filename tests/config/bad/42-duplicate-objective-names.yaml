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
    from: cam.flux
    target: max
  - {name: flux, from: cam.peak, target: max}
agent: {}

# expect: 15:12: objective name 'flux' is used twice (first at 42-duplicate-objective-names.yaml:12:11); give each objective its own name
