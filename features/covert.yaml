# Covert (paper §5.2, Wigness et al.): stay close to building edges, out of open areas.
# Radii in cells (at the robot's 0.25 m maps). The paper's Table 1 uses obstacle, road and grass
# with radii 5 and 10; latnav adds the camera's `building` class with radii 10 and 20 (2.5 m and
# 5 m): the obstacle map holds trees too, which are no cover for the demonstrator, and radius 10
# reaches only ~3.75 m, short of the 5.5 m over which the demonstrator's cost rises. Measured at
# full size, seeds 1-3 (docs/transfer.md): the pooled covert gap baseline − IOC went from
# −0.86 m (Table 1's set) to about +0.1 to +0.2 m.
# Features (13): obstacle, obstacle_blur5, obstacle_blur10, building, building_blur10,
# building_blur20, road, road_blur5, road_blur10, grass, grass_blur5, grass_blur10, bias.
name: covert
description: stay close to building edges and out of open areas (paper §5.2, plus a building map)
bias: true
maps:
  - source: obstacle
    radii: [5, 10]
  - source: building
    radii: [10, 20]
  - source: road
    radii: [5, 10]
  - source: grass
    radii: [5, 10]
