beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "${P}m1"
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

# expect: 5:13: macro 'P' is not defined; pass -m P=VALUE, set the environment variable P, or give a default under macros:
