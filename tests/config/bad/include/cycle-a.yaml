# part of the include-cycle case
include: cycle-b.yaml
