#!/usr/bin/env bash
# Builds latnav (Release) and runs every test. Installs the Debian dependencies first.
# Tests that use ../shared/data read it from LATNAV_DATA and skip, saying so, when unset.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
if [ -z "${LATNAV_DATA:-}" ] && [ -d ../shared/data ]; then export LATNAV_DATA="$(cd ../shared/data && pwd)"; fi
# Tests on explicitly: scripts/demo.sh may have configured the same build folder without them.
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DLATNAV_BUILD_TESTS=ON -DLATNAV_WERROR="${LATNAV_WERROR:-OFF}"
cmake --build build -j"$(nproc)"
ctest --test-dir build --output-on-failure --no-tests=error -j"$(nproc)" --timeout 900
