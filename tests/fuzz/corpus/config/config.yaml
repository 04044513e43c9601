# A relief configuration in the nested form; every key is a dotted parameter key.
map:
  resolution: 0.2
  length: 30
ground:
  th_dist: 0.07
  n_iter: 5
sensor:
  name: "vlp16"
backend: cpu
