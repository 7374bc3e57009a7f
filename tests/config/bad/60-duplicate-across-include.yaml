include: include/dof-m1.yaml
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

# expect: 60-duplicate-across-include.yaml:5:11: dof name 'm1' is used twice (first at 
