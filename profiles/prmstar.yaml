# A baseline beyond the paper (issue 10): the same layers, vehicle and time budget as
# profiles/baseline.yaml, another planner: OMPL PRM* in the Reeds-Shepp space (undirected roadmap) over the master grid.
format_version: 1
name: prmstar
description: "OMPL PRM* in the Reeds-Shepp space (undirected roadmap) over the master grid"
vehicle:
  footprint_box: [0.99, 0.67]
primitives:
  generate: {model: diff, headings: 16, turning_radius: 0.6, turn_in_place_cost: 2.0}
layers:
  - {name: static, type: static, file: ../examples/maps/campus.yaml}
  - {name: obstacles, type: log_odds, lethal_opacity: 0.35, min_hits_lethal: 3, max_cost: 100}
  - {name: inflation, type: inflation, inflation_radius_m: 1.2, cost_scaling_factor: 3.0, max_cost: 50}
  - {name: unknown, type: unknown, cost: 20}
cost:
  mode: integral
  base_cost_per_m: 1.0
  turn_in_place_cost_per_rad: 0.5
  unknown_cost: 20
planner:
  algorithm: prmstar
  space: reeds_shepp
  turning_radius: 0.6
  time_limit_s: 5.0
