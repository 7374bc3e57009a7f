beamline: t
prefix: "T:"
dofs:
  - name: m1
    readback: "T:rb"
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

# expect: 5:15: dof 'm1' has readback: but no setpoint:; add setpoint: PV
