# The default experiment: the 36-feature tracking scene (the paper's richest preset) over the dense
# obstacle field. `scripts/demo.sh` runs it.
include: tracking_dense.yaml
name: default
description: three moving targets, 36 observation features, obstacle-dense ridge-and-canyon seabed
