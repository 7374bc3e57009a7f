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
agent: {kernel: ard, kernel_selection: true}

# expect: 15:40: 'kernel_selection' in agent applies to kernel: latent only; remove it or set kernel: latent
