# alignd on the digital twin, KB-mirror variant (alignd-twin --variant kb4 --prefix TWIN:).
# Four DOFs: pitch and translation of the vertical and horizontal KB mirrors, searched +-0.1
# around the start (docs/twin.md). The camera, objectives and macros come from site/twin-common.yaml.
#   alignd check config/examples/twin-kb4.yaml -m P=TWIN:
# Schema: docs/config.md.
include: site/twin-common.yaml

beamline: twin KB mirrors (kb4)

dofs:
  - {name: kbv_pitch, motor: "${P}kbv_pitch", units: mrad, search: [-0.1, 0.1], limits: [-1, 1], group: kbv}
  - {name: kbv_trans, motor: "${P}kbv_trans", units: mm,   search: [-0.1, 0.1], limits: [-1, 1], group: kbv}
  - {name: kbh_pitch, motor: "${P}kbh_pitch", units: mrad, search: [-0.1, 0.1], limits: [-1, 1], group: kbh}
  - {name: kbh_trans, motor: "${P}kbh_trans", units: mm,   search: [-0.1, 0.1], limits: [-1, 1], group: kbh}

agent:
  init: {points: 8}
  acquisition: logei
  batch: 4
  stop: {max_evaluations: 64, plateau: {batches: 6, tolerance: 0.01}}
  seed: 1
  after: best

data:
  dir: alignd-data/twin-kb4
