beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [-1, 1]
    limits: [-2, 2]
  - name: m1
    motor: "T:m2"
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

# expect: 8:11: dof name 'm1' is used twice (first at 09-duplicate-dof-names.yaml:4:11); give each dof its own name
