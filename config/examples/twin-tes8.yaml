# alignd on the digital twin, TES-like variant (alignd-twin --variant tes8 --prefix TWIN:).
# Eight DOFs: a toroidal mirror (pitch, translation, yaw, horizontal translation) ahead of the
# two KB mirrors. The shared parts (macros, control, camera, objectives) come from the kb4 file.
# Run:   alignd check config/examples/twin-tes8.yaml -m P=TWIN:
include: twin-kb4.yaml        # its dofs come first; lists concatenate, mappings merge, this file wins

beamline: twin TES-like beamline (tes8)

dofs:
  - {name: tor_pitch,  motor: "${P}tor_pitch",  units: mrad, search: [-0.5, 0.5], limits: [-1.0, 1.0], group: tor}
  - {name: tor_trans,  motor: "${P}tor_trans",  units: mm,   search: [-0.5, 0.5], limits: [-1.0, 1.0], group: tor}
  - {name: tor_yaw,    motor: "${P}tor_yaw",    units: mrad, search: [-0.5, 0.5], limits: [-1.0, 1.0], group: tor}
  - {name: tor_htrans, motor: "${P}tor_htrans", units: mm,   search: [-0.5, 0.5], limits: [-1.0, 1.0], group: tor}

agent:
  init: {points: 24}
  batch: 4
  stop: {max_evaluations: 240, plateau: {batches: 8, tolerance: 0.01}}

data:
  dir: alignd-data/twin-tes8
