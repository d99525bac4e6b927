# The paper's IOC planner (Wigness et al., sections 3-4) as a latnav profile: the same lattice
# planner, vehicle and primitives as profiles/baseline.yaml, over the learned reward layer
# (cost per metre 3 + exp(theta^T phi), see learn/include/latnav/learn/MaxEntIoc.hpp) beside the
# log-odds obstacle layer (its opacity evidence and lethal cells) with a clearance margin.
# The weights and feature maps come from the command line:
#   latnav plan --profile profiles/ioc.yaml --behaviour B.yaml --site SITE/ --map M.yaml --start ... --goal ...
# or add `behaviour: B.yaml` and `site: SITE/` to the reward layer (paths relative to this file).
format_version: 1
name: ioc
description: lattice planner over the learned IOC reward beside the log-odds obstacle layer's lethal and unknown cells
vehicle:
  footprint_box: [0.99, 0.67]   # Clearpath Husky, the paper's robot
primitives:
  generate: {model: diff, headings: 16, turning_radius: 0.6, turn_in_place_cost: 2.0}
layers:
  - {name: static, type: static, file: ../examples/maps/campus.yaml}
  # The obstacle evidence as in the baseline: partially opaque cells (laser returns that did not
  # reach lethal) cost, lethal cells are lethal.
  - {name: obstacles, type: log_odds, lethal_opacity: 0.35, min_hits_lethal: 3, max_cost: 100}
  # The learned cost; its solid cells (LiDAR occupancy, camera buildings and trees) are lethal.
  - {name: reward, type: ioc_reward}
  # Clearance for tracking error: cells within 0.4 m of a lethal cell are lethal (no other cost,
  # so the learned costs stay as learned).
  - {name: clearance, type: inflation, inflation_radius_m: 0.4, inscribed_radius_m: 0.4, inscribed_lethal: true, cost_scaling_factor: 3.0, max_cost: 0}
  - {name: unknown, type: unknown, cost: 200}
cost:
  mode: integral
  base_cost_per_m: 0.01
  turn_in_place_cost_per_rad: 0.5
  unknown_cost: 200
planner:
  algorithm: arastar
  epsilon: 3.0
  final_epsilon: 1.0
  epsilon_step: 0.5
  time_limit_s: 5.0
