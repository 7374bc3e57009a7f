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
    analysis: {roi: "0,0,8,8"}
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 11:16: give the ROI of detector 'cam' as roi: [x, y, width, height] next to camera:, not inside analysis:
