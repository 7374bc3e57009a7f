# A real-beamline-style configuration, annotated: the KB mirror pair of a bending-magnet
# beamline, with a camera on the sample plane and an ion chamber. Every section and most keys
# appear; docs/config.md lists all keys with their defaults.
#
#   alignd check config/examples/bl08-kb-annotated.yaml            # validate, connect, report
#   alignd run   config/examples/bl08-kb-annotated.yaml -m CAM=XF:08BM-ES{Cam:2}
#
# Macros: ${NAME} (or $(NAME)) takes its value from -m NAME=VALUE, then the environment, then the
# macros: section below (and of included files); ${NAME=default} carries its own default.

include: site/bl08-common.yaml   # relative to this file; its lists come first, this file wins

beamline: 08-BM KB mirrors
prefix: "${SYS}{Align:KB}"        # the daemon's PVs: ...{Align:KB}Start, ...State, ...

macros:
  CAM: "XF:08BM-ES{Cam:1}"

control:
  trigger: "${SYS}-CT{Seq}Align-Cmd"   # start on this PV's rising edge instead of {Align:KB}Start

dofs:
  - name: vkb_pitch
    motor: "${SYS}-OP{KBv}Mtr:Pitch"   # a motor record: VAL, RBV, DMOV, HLM/LLM, VELO, RDBD, ...
    units: mrad
    search: [-0.25, 0.25]              # where the optimizer may look
    limits: [-0.5, 0.5]                # never exceeded; search must lie inside
    group: vkb                         # pitch and height of one mirror are coupled
    backlash: 0.01                     # approach from below, overshooting by 0.01 mrad
    approach: positive
    max_step: 0.1                      # no single move larger than this
    settle: 0.5                        # seconds after arrival before measuring
  - name: vkb_height
    motor: "${SYS}-OP{KBv}Mtr:Y"
    units: mm
    search: [-0.4, 0.4]
    limits: [-1.0, 1.0]
    group: vkb
    backlash: 0.005
    settle: 0.3
  - name: hkb_pitch
    motor: "${SYS}-OP{KBh}Mtr:Pitch"
    units: mrad
    search: [-0.25, 0.25]
    limits: [-0.5, 0.5]
    group: hkb
    backlash: 0.01
    approach: negative
  - name: hkb_bender                   # a piezo bender without a motor record: PVs by hand
    setpoint: "${SYS}-OP{KBh:Bnd}V-SP"
    readback: "${SYS}-OP{KBh:Bnd}V-I"
    units: V
    search: [10, 60]
    limits: [0, 100]
    tolerance: 0.05                    # arrived when |readback - setpoint| <= 0.05 V
    speed: 20                          # V/s, for move-time routing
    settle: 2.0
    active: false                      # recorded, held where it is, not optimized (yet)

detectors:
  - name: cam                          # joins i0 from the included file
    camera: "${CAM}"                   # areaDetector IOC prefix
    driver: "cam1:"                    # defaults: cam1: and image1:
    plugin: "image1:"
    roi: [256, 192, 512, 384]          # x, y, width, height in pixels
    average: 2                         # frames averaged per measurement
    analysis:                          # image analysis, keys of docs/imaging.md
      background: border
      border_width: 12
      threshold: noise
      threshold_k: 5
      gaussian_fit: true
      clip_margin: 2
      on_multiple_spots: warn          # this camera's own label effect

objectives:
  - {name: flux,    from: cam.flux / i0, transform: log, target: max}   # normalized by the ion chamber
  - {name: sigma_x, from: cam.sigma_x,   transform: log, target: min}
  - {name: sigma_y, from: cam.sigma_y,   transform: log, target: min, weight: 2}
  - name: centre_x                     # keep the spot near the middle of the ROI
    from: cam.centroid_x
    target: [480, 544]
  - name: round                        # a derived output: aspect ratio of the spot
    from: max(sigma_x, sigma_y) / min(sigma_x, sigma_y)
    constraint: [1, 4]                 # more elongated than 4:1 counts as invalid

validity:
  min_flux: 5000                       # counts; dimmer frames are invalid
  labels: {clipped: invalid, saturated: invalid, too_few_pixels: warn}
  model: true                          # learn where the beam is lost, avoid it

agent:
  init:
    points: 12                         # the current position, the point below, then Sobol
    current_first: true
    at:
      - {vkb_pitch: 0.05, vkb_height: 0.0, hkb_pitch: -0.05}
  acquisition: logei
  batch: 3
  batch_strategy: joint
  kernel: latent
  route: true
  refit_every: 1
  stop:
    max_evaluations: 90
    plateau: {batches: 5, tolerance: 0.01}
    exhausted: {batches: 3, fraction: 0.1}
    wall_clock: 1800                   # seconds
  seed: 8
  after: best                          # move to the best point found (or start, or stay)
