# latnav layer stack: one 32-bit float single-channel TIFF per layer, row 0 = top of the map
format: latnav_layer_stack
format_version: 1
latnav_version: 0.1.0
geometry:
  width: 2
  height: 2
  resolution: 0.5
  origin: [0, 0]
layers:
  - name: road
    type: cost
    units: cost/m
    file: layer0.tiff
metadata:
  {}
