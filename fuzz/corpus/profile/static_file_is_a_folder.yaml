# fuzz_profile found this (2026-12-25): a static layer whose file: names a folder (".") made
# yaml-cpp's LoadFile throw std::ios_base::failure. Now: an error naming the folder.
format_version: 1
name: folder_map
vehicle: {footprint_box: [0.6, 0.4]}
primitives: {generate: {model: car, turning_radius: 0.5}}
layers:
  - {name: static, type: static, file: .}
planner: {algorithm: astar, time_limit_s: 1}
