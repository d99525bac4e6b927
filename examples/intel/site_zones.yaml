# A-priori intel for examples/site (paper §5.3): zones of danger as circles around known threats,
# rasterised into the `avoidance` feature map by the cell-centre rule (perception/Intel.hpp).
#   latnav features build --set features/standard.yaml --intel examples/intel/site_zones.yaml ...
description: two zones of danger beside the road of the example site
circles:
  - center: [6.0, 15.5]      # [m], world frame
    radius: 2.5              # [m]
    name: zod_north
  - center: [11.0, 3.0]
    radius: 2.0
    name: zod_south
