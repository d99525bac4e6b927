# Edge of road (paper §5.1, Wigness et al.): keep to the road but close to the grass.
# Radii in cells, as in the paper. Features (10): obstacle, obstacle_blur4, road, road_blur3,
# road_blur6, grass, grass_blur3, grass_blur6, grass_blur9, bias.
name: edge_of_road
description: keep to the road but close to the grass (paper §5.1)
bias: true
maps:
  - source: obstacle
    radii: [4]
  - source: road
    radii: [3, 6]
  - source: grass
    radii: [3, 6, 9]
