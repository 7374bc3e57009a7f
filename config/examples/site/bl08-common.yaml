# Shared by every alignd configuration of beamline 08-BM: who may write the daemon's control
# PVs, the detectors, and where data goes. Included by ../bl08-kb-annotated.yaml.
macros:
  SYS: "XF:08BM"

control:
  write_hosts: [xf08bm-ws1, xf08bm-ws2, localhost]

detectors:
  - name: i0                             # ion chamber upstream of the KB pair
    pv: "${SYS}-BI{IC:0}Cur-I"
    units: nA
    average: 5

data:
  dir: /var/lib/alignd/08bm
