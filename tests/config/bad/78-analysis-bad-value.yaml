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
      threshold_k: lots
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 12:20: image analysis option 'threshold_k': 'lots' is not a number; fix 'threshold_k' in the analysis of detector 'cam'
