# Shared by twin-kb4.yaml and twin-tes8.yaml: everything but the DOFs and the budget.
# The twin's PVs, units and ranges are in docs/twin.md.
prefix: "${P}ALIGN:"          # the daemon's own PVs: TWIN:ALIGN:Start, TWIN:ALIGN:State, ...

macros:
  P: "TWIN:"                  # default; -m P=... or the environment variable P override it

control:
  write_hosts: [localhost]

detectors:
  - name: cam
    camera: "${P}"            # areaDetector IOC prefix: ${P}cam1:..., ${P}image1:ArrayData
    roi: [0, 0, 640, 480]     # the twin's whole frame (0.8 x 0.6 mm at 1.25 um per pixel)

# Eq. 12 of Morris et al.: maximize log flux - log sigma_x - log sigma_y (the twin's fitness).
objectives:
  - {name: flux,    from: cam.flux,    transform: log, target: max}
  - {name: sigma_x, from: cam.sigma_x, transform: log, target: min}
  - {name: sigma_y, from: cam.sigma_y, transform: log, target: min}

validity:
  min_flux: 1000              # ADU above background; in the KB corners the beam misses the camera
