#!/usr/bin/env bash
# Set up, build, and run the whole test suite with CTest (parallel on all cores).
# HOV_SANITIZE=1 builds into build-asan/ with AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ "${HOV_SANITIZE:-0}" = "1" ]; then
  export HOV_BUILD_DIR="${HOV_BUILD_DIR:-$root/build-asan}"
  export HOV_BUILD_TYPE="${HOV_BUILD_TYPE:-RelWithDebInfo}"
  bash "$root/tools/build.sh" -DHOV_SANITIZE=ON
else
  bash "$root/tools/build.sh"
fi
build_dir="${HOV_BUILD_DIR:-$root/build}"
cd "$build_dir"
ctest --output-on-failure -j "$(nproc)" --timeout 900
