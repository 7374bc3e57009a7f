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
  - {name: i0, pv: "T:I0", roi: [0, 0, 4, 4]}
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 11:28: unknown key 'roi' in detector 'i0'; the valid keys are name, pv, units, average
