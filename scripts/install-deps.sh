#!/usr/bin/env bash
# Installs latnav's build and run dependencies from Debian 12 packages.
# Idempotent: packages already present are skipped; safe to run repeatedly.
set -euo pipefail

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev libompl-dev libfcl-dev libopencv-dev liburdfdom-dev libtinyxml2-dev
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev zlib1g-dev libgeographiclib-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  librosbag-storage-dev libnav-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev
  pybind11-dev python3-numpy python3-pytest python3-matplotlib
  slurm-wlm munge
  clang libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
