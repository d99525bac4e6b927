# Covert (paper §5.2, Wigness et al.): stay close to building edges, out of open areas.
# Radii in cells, as in the paper. Features (10): obstacle, obstacle_blur5, obstacle_blur10,
# road, road_blur5, road_blur10, grass, grass_blur5, grass_blur10, bias.
name: covert
description: stay close to building edges and out of open areas (paper §5.2)
bias: true
maps:
  - source: obstacle
    radii: [5, 10]
  - source: road
    radii: [5, 10]
  - source: grass
    radii: [5, 10]
