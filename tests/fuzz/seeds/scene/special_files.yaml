include: [f1.yaml, f2.yaml]
#--file--
#fifo
#--file--
#link:/dev/zero
