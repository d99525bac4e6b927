#!/usr/bin/env bash
# The main job: builds latnav and runs the demo (today: plans across an embedded site with
# A*, weighted A* and ARA*; pictures, plan CSVs and tables in out/demo/). With ../shared/data
# present it also runs the SBPL benchmark suite into out/bench.jsonl.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLATNAV_BUILD_TESTS=OFF
cmake --build build -j"$(nproc)" --target latnav
mkdir -p out
./build/latnav demo --out out/demo
if [ -z "${LATNAV_DATA:-}" ] && [ -d ../shared/data ]; then export LATNAV_DATA="$(cd ../shared/data && pwd)"; fi
if [ -n "${LATNAV_DATA:-}" ]; then
  rm -f out/bench.jsonl
  ./build/latnav bench --suite sbpl --out out/bench.jsonl > /dev/null
  echo "benchmark results: out/bench.jsonl"
fi
