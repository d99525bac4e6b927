# The standard feature set (paper §5.3 zone-of-danger avoidance and §5.4 on-line learning,
# Wigness et al.). Behaviours that use it differ only by their weights. Radii in cells.
# Features (21): for each of obstacle, road, grass, avoidance the binary map and its blurred
# copies at 1, 2, 3, 4 cells (4 maps + 16 blurred copies), then bias.
# "avoidance" is the zones of danger given as intel (latnav features build --intel).
name: standard
description: zone-of-danger avoidance and on-line learning (paper §5.3, §5.4)
bias: true
maps:
  - source: obstacle
    radii: [1, 2, 3, 4]
  - source: road
    radii: [1, 2, 3, 4]
  - source: grass
    radii: [1, 2, 3, 4]
  - source: avoidance
    radii: [1, 2, 3, 4]
