# The simulated demonstrator's ("the human's") preferences and vehicle (sim/Demonstrator.hpp).
# These parameters are fixed before any result is looked at: experiments read this one file and
# must not tune it to make the learner look good. Costs are per metre, in the demonstrator's own
# terms (distances to the road edge, buildings, solid cells and zones), not latnav's features.
format: latnav_demonstrator
format_version: 1
plan_resolution_m: 0.0          # 0: plan at the world's resolution
vehicle_half_width_m: 0.4       # lethal within this distance of a solid cell
edge_of_road:
  offset_m: 1.0                 # preferred distance from the road edge
  weight: 1.0                   # cost 1 + weight * (d_edge - offset)^2 on road ...
  cost_cap: 6.0                 # ... capped here
  grass_cost: 8.0               # drivable, avoided
covert:
  distance_m: 2.5               # stay within this distance of building walls
  weight: 1.0                   # cost 1 + weight * max(0, d_building - distance)^exponent ...
  exponent: 2.0
  cost_cap: 10.0                # ... capped here
zone_avoidance:                 # edge of road, plus:
  margin_m: 1.0                 # lethal within zone radius + margin
  decay_m: 3.0                  # smooth penalty cost * (1 - c / decay)^2 beyond the margin
  cost: 5.0
keep_right:                     # edge of road, on the right half of the road in the direction of travel (issue 23):
  wrong_side_cost: 6.0          # per metre on the left half (the edge-of-road cap); fixed 2026-12-24 before any keep_right result
smoothing:
  spacing_m: 0.25
  iterations: 30
  weight: 0.5
drive:
  dt_s: 0.05
  log_rate_hz: 5.0              # the executed trajectory's sample rate, like a GPS log
  steering_noise_radps: 0.05
  speed_noise_mps: 0.02
  noise_correlation_s: 1.0
  time_limit_s: 600.0
  tracker:
    lookahead_m: 1.0
    lookahead_gain_s: 1.0
    max_lookahead_m: 2.5
    max_speed_mps: 1.0
    min_speed_mps: 0.1
    max_accel_mps2: 0.5
    max_decel_mps2: 1.0
    max_yaw_rate_radps: 1.0
    max_lateral_accel_mps2: 0.5
    goal_tolerance_m: 0.3
    stop_speed_mps: 0.15
    search_window_m: 3.0
    rotate_in_place_rad: 1.6
    curvature_window_m: 0.5
