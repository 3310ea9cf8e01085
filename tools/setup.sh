#!/usr/bin/env bash
# Installs, on Debian 12, every package this project needs to build and test. Idempotent: it only
# calls apt-get when something is missing. Runs as root (or with sudo available).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libglpk-dev libzstd-dev zlib1g-dev
  libfastrtps-dev libfastcdr-dev fastddsgen fastdds-tools
  iproute2 nftables openssl procps util-linux libxml2-utils
  dpkg-dev systemd libsystemd-dev libssl-dev
  gnuplot-nox stress-ng chromium
  nlohmann-json3-dev libboost-math-dev
  clang libclang-rt-14-dev
  cyclonedds-dev cyclonedds-tools
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node.js and npm, for the tests' independent MCAP/CDR readers (npm packages, tests/mcap): by
# command, since a machine may have them from another source (e.g. NodeSource's nodejs).
if ! command -v node >/dev/null || ! command -v npm >/dev/null; then
  missing+=(nodejs npm)
fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "[setup] all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "[setup] installing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "[setup] done"
