# A profile that names its vehicle (issue 18): the skid-steer rover of examples/vehicles/. Its
# footprint is the URDF's (the convex hull of the collision geometry) and the generated primitives
# follow its drive (skid steer with turn in place: diff) and limits; see docs/reference.md.
#   latnav plan --profile profiles/rover.yaml --start 5,35,0 --goal 50,35,0
format_version: 1
name: rover
description: the skid-steer rover of examples/vehicles on the example campus map, A* over static and inflation layers
vehicle:
  urdf: ../examples/vehicles/skid_steer_rover.urdf
  limits: ../examples/vehicles/skid_steer_rover.limits.yaml
primitives:
  generate: {headings: 16, turning_radius: 0.6}   # model and resolution: the vehicle's and the map's
layers:
  - {name: static, type: static, file: ../examples/maps/campus.yaml}
  - {name: inflation, type: inflation, inflation_radius_m: 0.6, cost_scaling_factor: 3.0}
cost:
  mode: integral
  base_cost_per_m: 1.0
  unknown_cost: 50
planner:
  algorithm: arastar
  epsilon: 3.0
  final_epsilon: 1.0
  time_limit_s: 2.0
