#!/usr/bin/env bash
# ThreadSanitizer build of learn_tests and a run of the on-line trainer's tests (planning and
# retraining concurrently; a plan sees one whole weight vector). Exits non-zero on the first race
# or lock-order report. TSAN_SIM=1 also builds experiments_tests and runs the on-line scenario under TSan
# (experiments_tests' Online*: about 5 min more on 2 loaded cores, the scenario trains and plans).
#   scripts/tsan.sh [build-dir] [gtest filter]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build-tsan}"
filter="${2:-Online*:DemonstrationStore*}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLATNAV_TSAN=ON -DLATNAV_WERROR=ON \
  -DLATNAV_BUILD_BENCHMARKS=OFF
targets=(learn_tests)
if [ "${TSAN_SIM:-0}" != 0 ]; then targets+=(experiments_tests); fi
ninja -C "$build" -j"${JOBS:-1}" "${targets[@]}"
# halt_on_error: the first race fails the run; second_deadlock_stack for lock-order reports;
# tsan.supp: libstdc++ 12's atomic<shared_ptr> and GDAL's own mutexes (see the file).
# TSAN_SUPPRESS=0 runs without it.
supp=""
if [ "${TSAN_SUPPRESS:-1}" != 0 ]; then supp="suppressions=$root/scripts/tsan.supp"; fi
export TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 $supp ${TSAN_OPTIONS:-}"
"$build/tests/learn_tests" --gtest_filter="$filter"
if [ "${TSAN_SIM:-0}" != 0 ]; then "$build/tests/experiments_tests" --gtest_filter='Online*'; fi
