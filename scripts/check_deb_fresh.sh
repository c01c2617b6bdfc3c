#!/usr/bin/env bash
# Builds fieldslam's .deb (CPack) from a build folder and checks it on a *fresh* Debian 12: a
# minbase bookworm made with debootstrap in a temporary folder, where nothing but the base system
# is installed. There `apt-get install ./fieldslam_*.deb` must pull every runtime and development
# dependency by name (Depends only, no Recommends); the fieldslam command simulates a short canal
# flight; then only a user's build tools (cmake, g++, ninja-build, pkg-config) are installed, and
# the embedding example is built against the package with find_package(fieldslam CONFIG) and once
# more with pkg-config, and run on the flight. Needs root, debootstrap (installed if missing) and
# Debian's package registry; takes about 10 minutes and 2 GB under /var/tmp.
#   scripts/check_deb_fresh.sh [BUILD_DIR]      (default: build)
#   KEEP=1 scripts/check_deb_fresh.sh           (keep the chroot; its mounts are released)
#   MIRROR=URL SECURITY_MIRROR=URL ...          (default: deb.debian.org)
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
mirror="${MIRROR:-http://deb.debian.org/debian}"
security="${SECURITY_MIRROR:-http://deb.debian.org/debian-security}"
if [ "$(id -u)" -ne 0 ]; then
  echo "check_deb_fresh.sh needs root (debootstrap, chroot, mount)" >&2
  exit 1
fi
if ! command -v debootstrap >/dev/null; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -qq debootstrap >/dev/null 2>&1 ||
    { apt-get update -qq && apt-get install -y -qq debootstrap >/dev/null; }
fi
start=$SECONDS
work="$(mktemp -d /var/tmp/fieldslam-deb-fresh.XXXXXX)"
root="$work/root"

# Every mount under the chroot, deepest first (ours and any debootstrap left behind).
release_mounts() {
  local m
  for m in $(awk -v r="$root/" 'index($2, r) == 1 {print $2}' /proc/self/mounts | sort -r); do
    umount "$m" 2>/dev/null || umount -l "$m" || true
  done
}
cleanup() {
  local rc=$?
  release_mounts
  if awk -v r="$root/" 'index($2, r) == 1 {found=1} END {exit !found}' /proc/self/mounts; then
    echo "still mounted under $root: not removing $work" >&2
  elif [ "${KEEP:-0}" = "1" ]; then
    echo "kept $work (chroot: $root)"
  else
    rm -rf --one-file-system "$work"
  fi
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
# On failure: the step and the end of its log.
fail() {
  echo "FAILED: $1 (log: $2)" >&2
  tail -n 40 "$2" >&2
  exit 1
}

(cd "$build" && cpack -G DEB -B "$work/deb" >"$work/cpack.log" 2>&1) || fail cpack "$work/cpack.log"
deb="$(ls "$work"/deb/fieldslam_*.deb)"
echo "built $(basename "$deb") ($(du -h "$deb" | cut -f1)); depends: $(dpkg-deb -f "$deb" Depends)"

debootstrap --variant=minbase bookworm "$root" "$mirror" >"$work/debootstrap.log" 2>&1 ||
  fail "debootstrap --variant=minbase bookworm" "$work/debootstrap.log"
base_packages=$(chroot "$root" dpkg-query -W -f='${db:Status-Abbrev}\n' | grep -c '^ii')
echo "fresh bookworm minbase: $base_packages packages ($((SECONDS - start)) s so far)"

rm -f "$root/etc/apt/sources.list"
cat >"$root/etc/apt/sources.list.d/debian.sources" <<EOF
Types: deb
URIs: $mirror
Suites: bookworm bookworm-updates
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg

Types: deb
URIs: $security
Suites: bookworm-security
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
cp /etc/resolv.conf "$root/etc/resolv.conf"
# No service starts inside the chroot.
printf '#!/bin/sh\nexit 101\n' >"$root/usr/sbin/policy-rc.d"
chmod 755 "$root/usr/sbin/policy-rc.d"
for dir in /proc /dev /dev/pts; do
  mkdir -p "$root$dir"
  mount --bind "$dir" "$root$dir"
done

# Only what a user would have: the .deb, the example (installed/ and the sources it references
# with ../) and the configs. No header or CMake file of the source tree.
check="$root/root/check"
mkdir -p "$check/apps" "$check/logs"
cp "$deb" "$check/"
cp -r apps/examples "$check/apps/"
cp -r configs "$check/"
cat >"$check/inside.sh" <<'EOF'
set -euo pipefail
cd /root/check
export DEBIAN_FRONTEND=noninteractive
# step NAME COMMAND...: the command's output to logs/NAME.log, its end printed if it fails.
step() {
  local name="$1"
  shift
  "$@" >"logs/$name.log" 2>&1 || {
    echo "FAILED: $name: $*" >&2
    tail -n 40 "logs/$name.log" >&2
    exit 1
  }
}
newly() { sed -n 's/^[0-9]* upgraded, \([0-9]*\) newly installed.*/\1/p' "logs/$1.log"; }
step apt-update apt-get update
# Depends only: a dependency that only a Recommends brings would pass unseen otherwise.
step install-deb apt-get install -y --no-install-recommends ./fieldslam_*.deb
echo "apt-get install ./fieldslam_*.deb: $(newly install-deb) newly installed packages"
command -v fieldslam
if ldd /usr/bin/fieldslam | grep 'not found'; then
  echo "FAILED: /usr/bin/fieldslam needs libraries that the package's Depends do not bring" >&2
  exit 1
fi
# The fieldslam command with the package's dependencies alone, before any build tool.
step simulate fieldslam simulate --config configs/sim_canal_small.yaml --out /tmp/flight \
  --duration 12 --no-camera
echo "fieldslam simulate: $(du -sh /tmp/flight | cut -f1) flight in /tmp/flight"

step install-tools apt-get install -y --no-install-recommends cmake g++ ninja-build pkg-config
echo "user's build tools (cmake g++ ninja-build pkg-config): $(newly install-tools) more packages"
step pkg-config pkg-config --cflags --libs fieldslam
echo "pkg-config --cflags --libs fieldslam: $(cat logs/pkg-config.log)"

# find_package(fieldslam CONFIG) with the default prefix (/usr): no CMAKE_PREFIX_PATH.
step configure cmake -S apps/examples/installed -B /tmp/example -G Ninja -DCMAKE_BUILD_TYPE=Release
step build cmake --build /tmp/example
grep -o 'Found [A-Za-z0-9_]*: [^ ]*' logs/configure.log | sed 's/^/  cmake: /' || true
step run bash -c '/tmp/example/embed_system configs/lidar_inertial.yaml /tmp/flight >/tmp/out.txt'
# The same program built with pkg-config only.
step build-pc bash -c 'c++ -O1 -o /tmp/embed_system_pc apps/examples/embed_system.cpp \
  $(pkg-config --cflags --libs fieldslam)'
step run-pc bash -c '/tmp/embed_system_pc configs/lidar_inertial.yaml /tmp/flight >/tmp/out_pc.txt'
if ! cmp -s /tmp/out.txt /tmp/out_pc.txt; then
  echo "FAILED: embed_system built with pkg-config prints other states than with CMake" >&2
  exit 1
fi
lines=$(wc -l </tmp/out.txt)
tracking=$(grep -c ' tracking ' /tmp/out.txt || true)
echo "embed_system against /usr (CMake and pkg-config alike): $lines IMU-rate states," \
     "$tracking tracking"
test "$lines" -ge 2300
test "$tracking" -ge 1000
echo "packages in the chroot at the end: $(dpkg-query -W -f='${db:Status-Abbrev}\n' | grep -c '^ii')"
EOF
chroot "$root" /usr/bin/env -i PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
  HOME=/root LANG=C.UTF-8 /bin/bash /root/check/inside.sh
echo "ok: on a fresh bookworm the .deb pulls its dependencies, and the example builds and runs" \
     "against it ($((SECONDS - start)) s)"
