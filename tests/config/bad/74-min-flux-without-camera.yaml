beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [-1, 1]
    limits: [-2, 2]
detectors:
  - name: cam
    pv: "T:I0"
objectives:
  - name: flux
    from: cam
    target: max
agent: {}
validity: {min_flux: 10}

# expect: 16:22: validity.min_flux needs a camera detector to measure flux; add one or remove min_flux:
