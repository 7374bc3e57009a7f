# alignd on the digital twin, KB-mirror variant (alignd-twin --variant kb4 --prefix TWIN:).
# Four DOFs: the pitch and translation of the vertical and horizontal KB mirrors.
# Run:   alignd check config/examples/twin-kb4.yaml -m P=TWIN:
# Schema: docs/config.md.
beamline: twin KB mirrors (kb4)
prefix: "${P}ALIGN:"          # the daemon's own PVs: TWIN:ALIGN:Start, TWIN:ALIGN:State, ...

macros:
  P: "TWIN:"                  # default; -m P=... or the environment variable P override it

control:
  write_hosts: [localhost]

dofs:
  - {name: kbv_pitch, motor: "${P}kbv_pitch", units: mrad, search: [-1.0, 1.0], limits: [-2.0, 2.0], group: kbv}
  - {name: kbv_trans, motor: "${P}kbv_trans", units: mm,   search: [-0.5, 0.5], limits: [-1.0, 1.0], group: kbv}
  - {name: kbh_pitch, motor: "${P}kbh_pitch", units: mrad, search: [-1.0, 1.0], limits: [-2.0, 2.0], group: kbh}
  - {name: kbh_trans, motor: "${P}kbh_trans", units: mm,   search: [-0.5, 0.5], limits: [-1.0, 1.0], group: kbh}

detectors:
  - name: cam
    camera: "${P}"            # areaDetector IOC prefix: ${P}cam1:..., ${P}image1:ArrayData
    roi: [0, 0, 256, 256]

objectives:
  - {name: flux,    from: cam.flux,    transform: log, target: max}
  - {name: sigma_x, from: cam.sigma_x, transform: log, target: min}
  - {name: sigma_y, from: cam.sigma_y, transform: log, target: min}

validity:
  min_flux: 1000

agent:
  init: {points: 16}
  acquisition: logei
  batch: 4
  stop: {max_evaluations: 120, plateau: {batches: 6, tolerance: 0.01}}
  seed: 1
  after: best

data:
  dir: alignd-data/twin-kb4
