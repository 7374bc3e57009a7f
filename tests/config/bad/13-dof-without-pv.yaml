beamline: t
prefix: "T:"
dofs:
  - name: m1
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

# expect: 4:5: dof 'm1' has no PV; add motor: RECORD (a motor record) or setpoint: PV and readback: PV
