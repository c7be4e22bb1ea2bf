include: [f1.yaml, f2.yaml]
#--file--
include: f2.yaml
#--file--
include: f1.yaml
