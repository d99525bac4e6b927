#!/usr/bin/env bash
# The main job: builds latnav and runs the demo into out/:
#  - out/demo/: plans across an embedded procedural site with A*, weighted A* and ARA*
#    (pictures, plan CSVs, results.md / results.json);
#  - out/baseline/: the paper's baseline profile (profiles/baseline.yaml) on the example map,
#    and, with ../shared/data present, on Nav2's depot map;
#  - out/bench.jsonl: the SBPL benchmark suite (with ../shared/data).
#  - out/learn/: the edge-of-road experiment in miniature on examples/site (scripts/learn-demo.sh):
#    learned behaviour, reward and visitation pictures, baseline vs IOC plans, MHD table (mhd.md).
# Later issues extend this to the paper's experiments in simulation (tables and figures).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLATNAV_BUILD_TESTS=OFF
cmake --build build -j"$(nproc)" --target latnav
mkdir -p out/baseline
./build/latnav demo --out out/demo
# The edge-of-road experiment in miniature: features from raw sources, a behaviour learned from four
# demonstrations, baseline vs IOC plans and their MHD to a held-out demonstration (out/learn/mhd.md).
bash scripts/learn-demo.sh ./build/latnav out/learn
./build/latnav plan --profile profiles/baseline.yaml --start 3,3,0 --goal 57,37,1.57 \
  --out out/baseline/campus.csv --png out/baseline/campus.png | tee out/baseline/campus.txt
if [ -z "${LATNAV_DATA:-}" ] && [ -d ../shared/data ]; then export LATNAV_DATA="$(cd ../shared/data && pwd)"; fi
if [ -n "${LATNAV_DATA:-}" ]; then
  ./build/latnav plan --profile profiles/baseline.yaml --map "$LATNAV_DATA/maps/depot.yaml" \
    --start 2,2,0 --goal 25,12,1.57 --out out/baseline/depot.csv --png out/baseline/depot.png | tee out/baseline/depot.txt
  rm -f out/bench.jsonl
  ./build/latnav bench --suite sbpl --out out/bench.jsonl > /dev/null
  echo "benchmark results: out/bench.jsonl"
fi
echo "main job done: see out/demo, out/baseline, out/learn (mhd.md)"
