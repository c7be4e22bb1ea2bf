include: f1.yaml
name: chain
#--file--
include: f2.yaml
#--file--
include: f3.yaml
#--file--
include: common/world.yaml
