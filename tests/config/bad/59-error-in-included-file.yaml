include: include/typo-dof.yaml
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

# expect: typo-dof.yaml:5:5: unknown key 'limit' in dof 'm2'; did you mean 'limits'?
# expect: typo-dof.yaml:2:5: dof 'm2' has no 'limits'
