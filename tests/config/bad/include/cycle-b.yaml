# part of the include-cycle case
include: cycle-a.yaml
