# latnav behaviour: cost per cell length = 3 + exp(theta^T phi) (theta: the weights, phi: the features)
format_version: 1
latnav_version: 0.1.0
name: edge
model: {cost_per_cell: 3 + exp(theta^T phi), min_step_cost: 3}
feature_set: {name: edge_set, bias: true, maps: [{source: road, radii: [3, 6]}, {source: grass}]}
weights:
  road: -1.25
  road_blur3: 0.5
  road_blur6: 0.3333333333333333
  grass: 2
  bias: -0.1
training:
  demonstrations: [a.csv, b.csv]
  iterations: 12
  evaluations: 15
  status: converged
  log_likelihood: -123.456789012345
  initial_log_likelihood: ~
  held_out_log_likelihood: -55.5
  seconds: 1.5
  init: random
  seed: 42
