#!/usr/bin/env bash
# Builds the Debian package of the project: installs what is missing and builds build/ (Release,
# tools/build.sh), then `cpack -G DEB` into build/package/. Idempotent (the package is made again).
# Prints the package's path and its control fields. Install it on each computer with
# `apt install ./hov-ftc_VERSION_ARCH.deb` (README.md, "Install on the vehicle's computers").
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${HOV_BUILD_DIR:-$root/build}"
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,5p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
bash "$root/tools/build.sh"
out="$build_dir/package"
rm -rf "$out"
mkdir -p "$out"
echo "[package] cpack -G DEB into $out"
cpack --config "$build_dir/CPackConfig.cmake" -G DEB -B "$out" >"$out/cpack.log" 2>&1 ||
  { cat "$out/cpack.log" >&2; exit 1; }
rm -rf "$out/_CPack_Packages"
deb="$(ls "$out"/hov-ftc_*.deb)"
dpkg-deb --field "$deb" Package Version Architecture Depends Recommends
echo "[package] $deb"
