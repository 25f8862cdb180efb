#!/usr/bin/env bash
# Profile-guided build (GCC): an instrumented build renders the training scenes, then the same
# build directory is recompiled with the profile they left. The head frame of the performance
# benchmark is about 0.91x (1 thread) to 0.94x (2 threads) the plain build's (README,
# "Profile-guided build"); the build takes about twice as long.
#
#   cmake/pgo-build.sh        # into build-pgo/ (AVOL_BUILD_DIR chooses another directory)
#
# The training scenes: the head scene of the performance benchmark (ch2 + AAL, which
# bootstrap.sh installs with mricron-data; skipped without them) and every row of the effects
# benchmark (the nested-shells phantom and the head with each effect: lights, shadows,
# transparency, clipping, cropping, RGB colour, two volumes, manual objects). Code no scene runs
# is optimized as in the plain build (-fprofile-partial-training). The profile, in
# $build/pgo-profile, belongs to this compiler and these sources: every run starts a new one.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build=${AVOL_BUILD_DIR:-$root/build-pgo}
profile=$build/pgo-profile
"$root/cmake/bootstrap.sh" --packages-only
macros=$("${CXX:-c++}" -dM -E -x c++ /dev/null)
if ! grep -q "__GNUC__" <<<"$macros" || grep -q "__clang__" <<<"$macros"; then
  echo "pgo-build: the profile flags are GCC's; ${CXX:-c++} is not GCC" >&2
  exit 1
fi
jobs=$(nproc)
configure() {
  cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=$1" >/dev/null
}

# 1. Instrumented; the counters are updated atomically (frames are rendered on several threads).
rm -rf "$profile"
configure "-fprofile-generate -fprofile-update=atomic -fprofile-dir=$profile"
echo "pgo-build: instrumented build in $build" >&2
cmake --build "$build" -j"$jobs" --target attributedvolume-performance-benchmark attributedvolume-effects-benchmark

# 2. Training. The benchmarks render without a window, but VTK's renderer needs a display.
run=()
if [ -z "${DISPLAY:-}" ]; then
  run=(xvfb-run -a -s "-screen 0 1280x1024x24")
fi
echo "pgo-build: training" >&2
status=0
"${run[@]}" "$build/bin/attributedvolume-performance-benchmark" --head-only --frames 16 || status=$?
if [ "$status" -eq 77 ]; then
  echo "pgo-build: no head data (mricron-data): trained on the phantom alone" >&2
elif [ "$status" -ne 0 ]; then
  exit "$status"
fi
"${run[@]}" "$build/bin/attributedvolume-effects-benchmark" --frames 3 >/dev/null

# 3. Optimized with the profile; a function no scene ran is compiled as without it. A source
# edited after the training only warns on an incremental rebuild here (its profile no longer
# fits: run this script again).
configure "-fprofile-use -fprofile-dir=$profile -fprofile-partial-training -Wno-missing-profile -Wno-error=coverage-mismatch"
echo "pgo-build: optimized build in $build" >&2
cmake --build "$build" -j"$jobs"
