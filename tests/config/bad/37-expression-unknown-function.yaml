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
    from: ln(cam.flux)
    target: max
agent: {}

# expect: 13:11: cannot read the expression 'ln(cam.flux)' of objective 'flux': unknown function 'ln'; the functions are log, log10, exp, sqrt, abs, min, max; fix the expression
