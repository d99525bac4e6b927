# The paper's baseline planner (Wigness et al., section 4.4) as a latnav profile: an SBPL-style
# lattice planner over the obstacle evidence, with inflation (SBPL set-ups inflate; the paper
# notes its baseline keeps far from obstacles) and a relatively high cost for unknown space.
# No terrain features. `--map M.yaml` fills the static layer.
format_version: 1
name: baseline
description: lattice planner over obstacle evidence + inflation + unknown cost (ARA*, integral cost mode)
vehicle:
  footprint_box: [0.99, 0.67]   # Clearpath Husky, the paper's robot
primitives:
  generate: {model: diff, headings: 16, turning_radius: 0.6, turn_in_place_cost: 2.0}
layers:
  - {name: static, type: static, file: ../examples/maps/campus.yaml}
  # The paper's obstacle evidence: unthresholded laser opacity from scans (latnav map build / sensors).
  # Lethal from opacity 0.35 with 3 hits: a tree, which lets most beams through, still stops the
  # robot (at 0.8 the baseline drove through trees it had seen; measured in the quick suite).
  - {name: obstacles, type: log_odds, lethal_opacity: 0.35, min_hits_lethal: 3, max_cost: 100}
  - {name: inflation, type: inflation, inflation_radius_m: 1.2, cost_scaling_factor: 3.0, max_cost: 50}
  - {name: unknown, type: unknown, cost: 20}
cost:
  mode: integral
  base_cost_per_m: 1.0
  turn_in_place_cost_per_rad: 0.5
  unknown_cost: 20
planner:
  algorithm: arastar
  epsilon: 3.0
  final_epsilon: 1.0
  epsilon_step: 0.5
  time_limit_s: 5.0
