# alignd on the digital twin, TES-like variant (alignd-twin --variant tes8 --prefix TWIN:).
# Eight DOFs: the toroidal mirror (pitch, translation, yaw, horizontal translation) ahead of the
# two KB mirrors. The toroid's ranges are where misaligning that motor alone halves the flux
# through the secondary source aperture; the KB motors move +-0.25 (docs/twin.md).
#   alignd check config/examples/twin-tes8.yaml -m P=TWIN:
include: site/twin-common.yaml

beamline: twin TES-like beamline (tes8)

dofs:
  - {name: tor_pitch,  motor: "${P}tor_pitch",  units: urad, search: [-2.682, 2.679],   limits: [-50, 50],   group: tor_v}
  - {name: tor_trans,  motor: "${P}tor_trans",  units: mm,   search: [-0.0532, 0.0539], limits: [-0.5, 0.5], group: tor_v}
  - {name: tor_yaw,    motor: "${P}tor_yaw",    units: mrad, search: [-0.893, 0.889],   limits: [-5, 5],     group: tor_h}
  - {name: tor_htrans, motor: "${P}tor_htrans", units: mm,   search: [-0.0528, 0.0528], limits: [-0.5, 0.5], group: tor_h}
  - {name: kbv_pitch,  motor: "${P}kbv_pitch",  units: mrad, search: [-0.25, 0.25],     limits: [-1, 1],     group: kbv}
  - {name: kbv_trans,  motor: "${P}kbv_trans",  units: mm,   search: [-0.25, 0.25],     limits: [-1, 1],     group: kbv}
  - {name: kbh_pitch,  motor: "${P}kbh_pitch",  units: mrad, search: [-0.25, 0.25],     limits: [-1, 1],     group: kbh}
  - {name: kbh_trans,  motor: "${P}kbh_trans",  units: mm,   search: [-0.25, 0.25],     limits: [-1, 1],     group: kbh}

agent:
  init: {points: 16}
  acquisition: logei
  batch: 4
  stop: {max_evaluations: 160, plateau: {batches: 8, tolerance: 0.01}}
  seed: 1
  after: best

data:
  dir: alignd-data/twin-tes8
