beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    setpoint: "T:sp"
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

# expect: 5:12: dof 'm1' has both motor: and setpoint:/readback:; use motor: for a motor record or setpoint:/readback: for plain PVs, not both
