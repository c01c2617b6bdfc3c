#!/usr/bin/env bash
# Installs the Debian 12 packages fieldslam builds and tests with, only those missing.
# Idempotent: when everything is present it returns at once without touching apt.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  libeigen3-dev libceres-dev libsuitesparse-dev
  libopencv-dev libgdal-dev libcgal-dev
  libgeographiclib-dev libyaml-cpp-dev
  libcli11-dev nlohmann-json3-dev libtbb-dev libnanoflann-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  liblzf-dev zlib1g-dev libssl-dev clang-format
  liboctomap-dev
  libpcl-dev
  parallel
  clang-14 libfuzzer-14-dev
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  exit 0
fi

if [ "${1:-}" = "--list" ]; then
  printf '%s\n' "${missing[@]}"
  exit 0
fi

echo "fieldslam: installing missing Debian packages: ${missing[*]}" >&2
SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
    echo "fieldslam: need root (or sudo) to install: ${missing[*]}" >&2; exit 1
  fi
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
