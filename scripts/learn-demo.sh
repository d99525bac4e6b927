#!/usr/bin/env bash
# The paper's edge-of-road experiment in miniature, through the command-line tool, on the example
# site (examples/site: a road along 8 < y < 12, grass around it, a box only the LiDAR sees):
#  1. the feature stack from the raw sources (LiDAR scans, camera label images, intel);
#  2. a behaviour learned from four hand-driven edge-of-road demonstrations (examples/site/demos);
#  3. the baseline profile and the IOC profile (the same lattice planner over the learned reward
#     beside the log-odds obstacle layer) from the held-out demonstration's start to its goal;
#  4. the same behaviour learned on the planner's lattice (train --model lattice) and planned with;
#  5. the modified Hausdorff distance of the plans to the held-out demonstration, as a table.
# Usage: scripts/learn-demo.sh [latnav binary] [output folder]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-./build/latnav}"
out="${2:-out/learn}"
mkdir -p "$out"
site=examples/site
demos=(edge1.csv edge2.csv edge3.csv edge4.csv)

"$bin" features build --set features/edge_of_road.yaml --grid 80,80,0.25,0,0 \
  --scans $site/scans.csv --camera $site/camera.yaml --keyframes $site/keyframes.yaml \
  --classes $site/classes.yaml --intel examples/intel/site_zones.yaml \
  --out "$out/site" --png "$out/site.png" > "$out/features.txt"
"$bin" map build --scans $site/scans.csv --resolution 0.25 --padding 12 --out "$out/map.yaml" > "$out/map.txt"

"$bin" train --demos "${demos[@]/#/$site/demos/}" --held-out $site/demos/heldout.csv \
  --site "$out/site" --features features/edge_of_road.yaml --l2 0.1 --seed 1 --time-limit 30 \
  --out "$out/edge_of_road.yaml" --png "$out/train_visits.png" 2> "$out/train_progress.txt" | tee "$out/train.txt"

start=2.5,6.0,0
goal=17.5,7.0,0
"$bin" behaviour map --behaviour "$out/edge_of_road.yaml" --site "$out/site" --start 2.5,6.0 --goal 17.5,7.0 \
  --png "$out/heldout_visits.png" --cost-png "$out/learned_cost.png" --out "$out/most_likely.csv" > /dev/null

# The IOC profile: the baseline's vehicle, primitives and obstacle evidence, plus the learned reward.
cat > "$out/ioc.yaml" <<PROFILE
format_version: 1
name: ioc_edge_of_road
description: lattice planner over the learned edge-of-road reward beside the log-odds obstacle layer
vehicle:
  footprint_box: [0.99, 0.67]
primitives:
  generate: {model: diff, headings: 16, turning_radius: 0.6, turn_in_place_cost: 2.0}
layers:
  - {name: static, type: static, file: map.yaml}
  - {name: obstacles, type: log_odds, lethal_opacity: 0.8, min_hits_lethal: 3, max_cost: 100}
  - {name: reward, type: ioc_reward, behaviour: edge_of_road.yaml, site: site}
  - {name: unknown, type: unknown, cost: 20}
cost: {mode: integral, base_cost_per_m: 0.01, turn_in_place_cost_per_rad: 0.5, unknown_cost: 20}
planner: {algorithm: arastar, epsilon: 3.0, final_epsilon: 1.0, epsilon_step: 0.5, time_limit_s: 10.0}
PROFILE
"$bin" plan --profile profiles/baseline.yaml --map "$out/map.yaml" --scans $site/scans.csv --start $start --goal $goal \
  --out "$out/baseline.csv" --png "$out/baseline.png" > "$out/baseline.txt"
"$bin" plan --profile "$out/ioc.yaml" --scans $site/scans.csv --start $start --goal $goal \
  --out "$out/ioc.csv" --png "$out/ioc.png" > "$out/ioc.txt"

# The same behaviour learned on the planner's lattice (train --model lattice, docs/learning.md):
# the IOC profile's primitives, the per-primitive terms learned too, and the same planner.
"$bin" train --model lattice --profile "$out/ioc.yaml" --demos "${demos[@]/#/$site/demos/}" \
  --held-out $site/demos/heldout.csv --site "$out/site" --features features/edge_of_road.yaml --l2 0.1 --seed 1 \
  --time-limit 30 --out "$out/edge_of_road_lattice.yaml" 2> "$out/train_lattice_progress.txt" > "$out/train_lattice.txt" ||
  rc=$?
# Exit 3: the time limit ran out (a slow or loaded machine, a sanitizer build); the best weights so
# far were written with status deadline, and the plan uses them.
if [ "${rc:-0}" -ne 0 ] && [ "${rc:-0}" -ne 3 ]; then exit "$rc"; fi
sed -e 's/behaviour: edge_of_road.yaml/behaviour: edge_of_road_lattice.yaml/' -e 's/name: ioc_edge_of_road/name: ioc_lattice_edge_of_road/' \
  "$out/ioc.yaml" > "$out/ioc_lattice.yaml"
"$bin" plan --profile "$out/ioc_lattice.yaml" --scans $site/scans.csv --start $start --goal $goal \
  --out "$out/ioc_lattice.csv" --png "$out/ioc_lattice.png" > "$out/ioc_lattice.txt"
{
  echo "# Edge of road on the example site: plans vs the held-out demonstration"
  echo
  echo "ioc: the paper's learner (grid MaxEnt IOC); ioc_lattice: the same demonstrations learned on the planner's"
  echo "lattice (docs/learning.md); most_likely_cells: the grid model's most likely cell path."
  echo
  "$bin" evaluate mhd --reference $site/demos/heldout.csv \
    --trajectories baseline="$out/baseline.csv" ioc="$out/ioc.csv" ioc_lattice="$out/ioc_lattice.csv" \
    most_likely_cells="$out/most_likely.csv"
} | tee "$out/mhd.md"
