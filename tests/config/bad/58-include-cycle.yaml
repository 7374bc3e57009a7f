include: include/cycle-a.yaml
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
agent: {}

# expect: cycle-b.yaml:2:10: include cycle: 58-include-cycle.yaml -> cycle-a.yaml -> cycle-b.yaml -> cycle-a.yaml; remove one of these include: lines
