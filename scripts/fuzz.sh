#!/usr/bin/env bash
# Builds the libFuzzer harnesses of fuzz/ (clang, -fsanitize=fuzzer,address,undefined) in
# build-fuzz and runs each for a bounded time. Exits non-zero when any harness finds a crash, a
# leak, a timeout (an input taking over 10 s), an out-of-memory (over 2 GiB) or undefined
# behaviour; the input that did it is saved as build-fuzz/crashes/<harness>-crash-<sha1> (or
# leak-, timeout-, oom-). docs/fuzzing.md: running longer, reproducing a crash.
#   scripts/fuzz.sh [seconds-per-harness (default 60)] [harness ...]
# Seeds: fuzz/corpus/<harness>/ (small hand-written files), files of the repository (profiles/,
# examples/, tests/data/) and of LATNAV_DATA (../shared/data by default), copied into
# build-fuzz/seeds/<harness>/ at run time. New inputs libFuzzer finds stay in
# build-fuzz/corpus/<harness>/ and seed the next run. LATNAV_FUZZ_SEED: libFuzzer's -seed (default 1).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
cd "$root"
seconds="${1:-60}"
shift || true
build="${LATNAV_FUZZ_BUILD:-$root/build-fuzz}"
jobs="${JOBS:-2}"
# A fixed seed: two runs of the same build over the same seeds and corpus try the same inputs in
# the same order (a longer run tries more of them), so a finding in CI reproduces locally.
seed="${LATNAV_FUZZ_SEED:-1}"
if [ -z "${LATNAV_DATA:-}" ] && [ -d "$root/../shared/data" ]; then
  LATNAV_DATA="$(cd "$root/../shared/data" && pwd)"
fi
data="${LATNAV_DATA:-/nonexistent}"

if ! command -v "${CXX:-clang++}" >/dev/null; then
  echo "fuzz.sh: ${CXX:-clang++} not found (Debian: apt-get install clang libclang-rt-dev)" >&2
  exit 2
fi
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/latnav-ccache}"
export CCACHE_BASEDIR="$root"
export CCACHE_NOHASHDIR=1
mkdir -p "$build"
CC="${CC:-clang}" CXX="${CXX:-clang++}" cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DLATNAV_FUZZ=ON -DLATNAV_BUILD_TESTS=OFF -DLATNAV_BUILD_BENCHMARKS=OFF -DLATNAV_BUILD_PYTHON=OFF \
  -DLATNAV_WITH_ROSBAG=OFF -DBUILD_SHARED_LIBS=OFF >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"$jobs" --target latnav_fuzzers

# harness: seed files (globs; a missing one is skipped)
seeds_for() {
  case "$1" in
    mprim) echo "$data/sbpl/mprim/*.mprim" ;;
    nav2_lattice) echo "$data/primitives/nav2/*.json" ;;
    urdf) echo "$data/urdf/*.urdf examples/vehicles/*.urdf" ;;
    vehicle_limits) echo "examples/vehicles/*.limits.yaml" ;;
    sbpl_environment) echo "$data/sbpl/nav3d/env1.cfg" ;;
    carmen_log) echo "tests/data/carmen/*.log" ;;
    scan_csv) echo "examples/site/scans.csv" ;;
    feature_set) echo "features/*.yaml" ;;
    camera) echo "examples/site/camera.yaml" ;;
    keyframes) echo "examples/site/keyframes.yaml" ;;
    classes) echo "examples/site/classes.yaml features/rugd_terrain.yaml" ;;
    intel) echo "examples/intel/*.yaml" ;;
    pcd | ros_map | layer_stack | behaviour | demonstration | event_stream) echo "" ;;
    trajectory_csv) echo "examples/site/demos/*.csv" ;;
    profile) echo "profiles/*.yaml" ;;
    *) echo "fuzz.sh: unknown harness '$1'" >&2; return 1 ;;
  esac
}
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(mprim nav2_lattice urdf vehicle_limits sbpl_environment carmen_log scan_csv pcd ros_map
    feature_set camera keyframes classes intel layer_stack trajectory_csv behaviour demonstration profile
    event_stream)
fi

mkdir -p "$build/crashes" "$build/logs"
# The path-taking harnesses write their input to a scratch folder under TMPDIR (one per process).
export TMPDIR="$build/tmp"
rm -rf "$TMPDIR"
mkdir -p "$TMPDIR"
failed=()
for h in "${harnesses[@]}"; do
  globs=$(seeds_for "$h")
  if [ ! -x "$build/fuzz/fuzz_$h" ]; then
    echo "fuzz: $h skipped (not built; fuzz/CMakeLists.txt says why)"
    continue
  fi
  rm -rf "$build/seeds/$h"
  mkdir -p "$build/seeds/$h" "$build/corpus/$h"
  if [ -d "fuzz/corpus/$h" ]; then cp fuzz/corpus/"$h"/* "$build/seeds/$h/" 2>/dev/null || true; fi
  for f in $globs; do
    if [ -f "$f" ]; then cp "$f" "$build/seeds/$h/"; fi
  done
  chmod -R u+w "$build/seeds/$h"
  log="$build/logs/$h.log"
  echo "fuzz: $h for ${seconds} s ($(ls "$build/seeds/$h" | wc -l) seeds, $(ls "$build/corpus/$h" | wc -l) in the corpus)"
  # quarantine_size_mb=64: AddressSanitizer keeps freed memory in a quarantine (256 MB by default)
  # to catch use after free; with the redzones of the YAML readers' many small nodes that was most
  # of the ~760 MB a YAML harness grew to in 30 s (not a leak: docs/fuzzing.md, "Memory").
  if ASAN_OPTIONS="detect_leaks=1:quarantine_size_mb=64:${ASAN_OPTIONS:-}" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:${UBSAN_OPTIONS:-}" \
    "$build/fuzz/fuzz_$h" "$build/corpus/$h" "$build/seeds/$h" -max_total_time="$seconds" -timeout=10 \
    -rss_limit_mb=2048 -seed="$seed" -artifact_prefix="$build/crashes/$h-" -print_final_stats=1 >"$log" 2>&1; then
    grep -E '^(stat::number_of_executed_units|#[0-9]+ +DONE)' "$log" | tr '\n' ' ' || true
    echo
  else
    echo "fuzz: $h FAILED (log: $log)"
    # The report from its first line (libFuzzer's progress lines before it say nothing).
    sed -n '/ERROR: \|runtime error: \|==ERROR\|deadly signal/,$p' "$log" | head -n 60
    grep -E 'Test unit written to' "$log" || tail -n 20 "$log"
    failed+=("$h")
  fi
done
rm -rf "$TMPDIR"
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: failed: ${failed[*]}; inputs in $build/crashes/ (docs/fuzzing.md: reproducing a crash)"
  exit 1
fi
echo "fuzz: ${#harnesses[@]} harnesses, ${seconds} s each, no findings"
