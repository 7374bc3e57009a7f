dofs:
  - {name: m1, motor: "T:m1", search: [-1, 1], limits: [-2, 2]}
objectives:
  - {name: f, from: f, target: max}
agent: {}

# expect: 1:1: the top level has no 'beamline'; add beamline: NAME
# expect: 1:1: the top level has no 'prefix'; add prefix:
# expect: 1:1: the top level has no 'detectors'; add detectors:
# expect: 4:21: objective 'f' takes its value from 'f', but 'f' is neither a detector nor another objective; define a detector under detectors:
