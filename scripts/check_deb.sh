#!/usr/bin/env bash
# Builds fieldslam's .deb (CPack) from a build folder, installs it with apt-get (which pulls
# the Debian dependencies by name), builds the embedding example against the installed package
# and runs it on a short simulated flight. Needs root (or sudo) and Debian's package registry.
#   scripts/check_deb.sh [BUILD_DIR]            (default: build)
#   KEEP=1 scripts/check_deb.sh                 (leave the package installed)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
(cd "$build" && cpack -G DEB -B "$work/deb" >/dev/null)
deb="$(ls "$work"/deb/fieldslam_*.deb)"
echo "built $(basename "$deb"); depends: $(dpkg-deb -f "$deb" Depends)"
$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$deb" >/dev/null
cmake -S apps/examples/installed -B "$work/example" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$work/example" >/dev/null
fieldslam simulate --config configs/sim_canal_small.yaml --out "$work/flight" --duration 12 \
  --no-camera >/dev/null 2>&1
"$work/example/embed_system" configs/lidar_inertial.yaml "$work/flight" >"$work/out.txt"
lines=$(wc -l <"$work/out.txt")
tracking=$(grep -c ' tracking ' "$work/out.txt" || true)
echo "embed_system against /usr: $lines IMU-rate states, $tracking tracking"
test "$lines" -ge 2300
test "$tracking" -ge 1000
if [ "${KEEP:-0}" != "1" ]; then
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get remove -y -qq fieldslam >/dev/null
fi
echo "ok: the .deb installs, and the example builds and runs against it"
