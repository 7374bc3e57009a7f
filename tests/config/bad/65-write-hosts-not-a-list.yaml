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
control: {write_hosts: ws1}

# expect: 16:24: 'write_hosts' in control must be a list of host names, not 'ws1'
