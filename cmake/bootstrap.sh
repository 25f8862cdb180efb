#!/usr/bin/env bash
# Shared set-up of Examples/run-demo and Testing/run-tests: installs the Debian packages the
# project needs (as root with apt-get; otherwise prints the exact command and stops), then
# configures and builds into build/ (incremental on later runs). --packages-only: the packages
# alone (cmake/pgo-build.sh configures its own build).
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${AVOL_BUILD_DIR:-$root/build}

packages=(cmake g++ make pkg-config libvtk9-dev python3-vtk9 libglm-dev libgtest-dev
  libbenchmark-dev xvfb xauth mricron-data python3-numpy)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -eq 0 ]; then
    echo "bootstrap: installing ${missing[*]}" >&2
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
  else
    echo "bootstrap: missing Debian packages; install them with:" >&2
    echo "  sudo apt-get install ${missing[*]}" >&2
    exit 1
  fi
fi

if [ "${1:-}" = --packages-only ]; then
  exit 0
fi
if [ ! -f "$build/CMakeCache.txt" ]; then
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release ${AVOL_CMAKE_ARGS:-}
fi
cmake --build "$build" -j"$(nproc)"
