beamline: t
prefix: "T:"
dofs: []
detectors:
  - name: cam
    camera: "T:"
objectives:
  - name: flux
    from: cam.flux
    target: max
agent: {}

# expect: 3:7: dofs: is empty; list at least one degree of freedom
