#!/usr/bin/env bash
# ThreadSanitizer build of learn_tests and a run of the on-line trainer's tests (planning and
# retraining concurrently; a plan sees one whole weight vector). Not part of .ci/run.
#   scripts/tsan.sh [build-dir] [gtest filter]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$root/build-tsan}"
filter="${2:-Online*:DemonstrationStore*}"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DLATNAV_TSAN=ON -DLATNAV_WERROR=ON \
  -DLATNAV_BUILD_BENCHMARKS=OFF
ninja -C "$build" -j"${JOBS:-1}" learn_tests
# halt_on_error: the first race fails the run; second_deadlock_stack for lock-order reports;
# tsan.supp: libstdc++ 12's atomic<shared_ptr> (see the file). TSAN_SUPPRESS=0 runs without it.
supp=""
if [ "${TSAN_SUPPRESS:-1}" != 0 ]; then supp="suppressions=$root/scripts/tsan.supp"; fi
TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 $supp ${TSAN_OPTIONS:-}" \
  "$build/tests/learn_tests" --gtest_filter="$filter"
