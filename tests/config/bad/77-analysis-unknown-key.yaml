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
    analysis:
      border_widht: 4
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 12:7: unknown key 'border_widht' in the analysis of detector 'cam'; did you mean 'border_width'?
