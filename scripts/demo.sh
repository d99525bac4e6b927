#!/usr/bin/env bash
# The main job: builds latnav and runs the paper's experiments in simulation into out/experiments/
# (report.md: the paper's Tables 2, 3, 4 and 6 reproduced, with its numbers beside; figures;
# results.json; FULL=1 for the full suite), then the demos into out/:
#  - out/demo/: plans across an embedded procedural site with A*, weighted A* and ARA*
#    (pictures, plan CSVs, results.md / results.json);
#  - out/baseline/: the paper's baseline profile (profiles/baseline.yaml) on the example map,
#    and, with ../shared/data present, on Nav2's depot map;
#  - out/bench.jsonl: the SBPL benchmark suite (with ../shared/data).
#  - out/learn/: the edge-of-road experiment in miniature on examples/site (scripts/learn-demo.sh):
#    learned behaviour, reward and visitation pictures, baseline vs IOC plans, MHD table (mhd.md).
#  - out/keep_right/: beyond the paper (issue 23): keep-right demonstrations, the grid learner and
#    the lattice learner with a heading feature, the share of each planner's runs on the right half.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLATNAV_BUILD_TESTS=OFF
cmake --build build -j"$(nproc)" --target latnav
mkdir -p out/baseline
# The paper's experiments in the simulator: tables beside the paper's, figures, JSON.
if [ "${FULL:-0}" = "1" ]; then
  ./build/latnav experiment run paper --out out/experiments > out/experiments.txt
else
  ./build/latnav experiment run paper --quick --out out/experiments > out/experiments.txt
fi
cat out/experiments/report.md
./build/latnav demo --out out/demo
# The edge-of-road experiment in miniature: features from raw sources, a behaviour learned from four
# demonstrations, baseline vs IOC plans and their MHD to a held-out demonstration (out/learn/mhd.md).
bash scripts/learn-demo.sh ./build/latnav out/learn
# Beyond the paper (issue 23): keeping to the right of the road, which only a model with headings can
# learn (docs/learning.md). FULL=1 runs it at full size.
if [ "${FULL:-0}" = "1" ]; then
  ./build/latnav experiment run paper --only keep_right --out out/keep_right > out/keep_right.txt
else
  ./build/latnav experiment run paper --quick --only keep_right --out out/keep_right > out/keep_right.txt
fi
# ARA* is anytime: when the profile's time limit (5 s) ends the search before epsilon 1 (a loaded
# machine), latnav writes the best plan so far and exits 3. That is a result here, not a failure.
plan_anytime() {
  local rc=0
  "$@" || rc=$?
  if [ "$rc" -eq 3 ]; then echo "(the profile's time limit ended the search first: status and the best plan so far above)"; rc=0; fi
  return "$rc"
}
plan_anytime ./build/latnav plan --profile profiles/baseline.yaml --start 3,3,0 --goal 57,37,1.57 \
  --out out/baseline/campus.csv --png out/baseline/campus.png | tee out/baseline/campus.txt
if [ -z "${LATNAV_DATA:-}" ] && [ -d ../shared/data ]; then export LATNAV_DATA="$(cd ../shared/data && pwd)"; fi
if [ -n "${LATNAV_DATA:-}" ]; then
  plan_anytime ./build/latnav plan --profile profiles/baseline.yaml --map "$LATNAV_DATA/maps/depot.yaml" \
    --start 2,2,0 --goal 25,12,1.57 --out out/baseline/depot.csv --png out/baseline/depot.png | tee out/baseline/depot.txt
  rm -f out/bench.jsonl
  ./build/latnav bench --suite sbpl --out out/bench.jsonl > /dev/null
  echo "benchmark results: out/bench.jsonl"
fi
echo "main job done: see out/experiments/report.md, out/demo, out/baseline, out/learn (mhd.md), out/keep_right/report.md"
