#!/usr/bin/env bash
# Set up, build, and run the whole test suite with CTest (parallel on all cores), then a bounded
# run of every fuzz target (tools/fuzz.sh: clang, libFuzzer, 20 s each; HOV_FUZZ_SECONDS to change,
# 0 to skip; not with the sanitizer builds, which test the same code otherwise).
# HOV_SANITIZE=1 builds into build-asan/ with AddressSanitizer + UndefinedBehaviorSanitizer;
# HOV_TSAN=1 into build-tsan/ with ThreadSanitizer (suppressions: tests/tsan.supp, each explained).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [ "${HOV_TSAN:-0}" = "1" ]; then
  export HOV_BUILD_DIR="${HOV_BUILD_DIR:-$root/build-tsan}"
  export HOV_BUILD_TYPE="${HOV_BUILD_TYPE:-RelWithDebInfo}"
  export TSAN_OPTIONS="suppressions=$root/tests/tsan.supp halt_on_error=1 second_deadlock_stack=1 ${TSAN_OPTIONS:-}"
  bash "$root/tools/build.sh" -DHOV_TSAN=ON
elif [ "${HOV_SANITIZE:-0}" = "1" ]; then
  export HOV_BUILD_DIR="${HOV_BUILD_DIR:-$root/build-asan}"
  export HOV_BUILD_TYPE="${HOV_BUILD_TYPE:-RelWithDebInfo}"
  bash "$root/tools/build.sh" -DHOV_SANITIZE=ON
else
  bash "$root/tools/build.sh"
fi
build_dir="${HOV_BUILD_DIR:-$root/build}"
cd "$build_dir"
status=0
ctest --output-on-failure -j "$(nproc)" --timeout 900 || status=$?
fuzz_seconds="${HOV_FUZZ_SECONDS:-20}"
if [ "${HOV_TSAN:-0}" != "1" ] && [ "${HOV_SANITIZE:-0}" != "1" ] && [ "$fuzz_seconds" != "0" ]; then
  bash "$root/tools/fuzz.sh" "$fuzz_seconds" || status=1
fi
exit $status
