#!/usr/bin/env bash
# Installs what is missing (tools/setup.sh) and builds the project into build/ (Release).
# Idempotent. Extra arguments are passed to CMake's configure step (e.g. -DHOV_SANITIZE=ON).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${HOV_BUILD_DIR:-$root/build}"
bash "$root/tools/setup.sh"
cmake -S "$root" -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${HOV_BUILD_TYPE:-Release}" "$@" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
