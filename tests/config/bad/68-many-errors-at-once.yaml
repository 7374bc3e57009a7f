beamline: t
prefix: "T:"
dofs:
  - name: m1
    motor: "T:m1"
    search: [-3, 1]
    limits: [-2, 2]
  - name: m1
    motor: "T:m2"
    search: [0, 1]
    limits: [0, 2]
    settle: soon
detectors:
  - name: cam
    camera: "T:"
objectives:
  - {name: flux, from: cam.flx, target: max}
  - {name: size, from: cam.sigma_x, target: smallest}
agent: {batch: 0, sed: 1}

# expect: 6:13: search [-3, 1] of dof 'm1' reaches outside its limits [-2, 2]
# expect: 8:11: dof name 'm1' is used twice
# expect: 12:13: 'settle' in dof 'm1' must be a number, not 'soon'
# expect: 17:24: objective 'flux' takes its value from 'cam.flx', but camera 'cam' has no output 'flx'; did you mean 'cam.flux'?
# expect: 18:45: 'target' in objective 'size' must be one of max, min, not 'smallest'
# expect: 19:16: 'batch' in agent must be at least 1, not 0
# expect: 19:19: unknown key 'sed' in agent; did you mean 'seed'?
