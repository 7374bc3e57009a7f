- beamline: t
- dofs: []

# expect: 1:1: the file must be a YAML mapping of sections (beamline:, dofs:, ...), not a list
