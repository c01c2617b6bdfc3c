#!/usr/bin/env bash
# The embedding example against an installed fieldslam: `cmake --install` into a staging
# DESTDIR, the example configured and built there with CMAKE_PREFIX_PATH (find_package(fieldslam
# CONFIG)) and once more with pkg-config, then run on a simulated canal flight; it must print the
# state at IMU rate and reach tracking. Usage: install_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build="$1"
src="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
DESTDIR="$work/stage" cmake --install "$build" --prefix /usr/local >/dev/null
prefix="$work/stage/usr/local"
test -f "$prefix/include/fieldslam/api/system.hpp"
# lib/ or lib/<multiarch>/, as GNUInstallDirs chose for the build's prefix.
pcdir="$(dirname "$(find "$prefix" -name fieldslam.pc | head -1)")"
test -f "$pcdir/fieldslam.pc"
test -f "$pcdir/../cmake/fieldslam/fieldslamConfig.cmake"
# The example is compiled with the build's own compiler and linker flags: a sanitizer build's
# libraries (scripts/sanitize.sh) link only into a program built with the same -fsanitize.
cxx_flags="$(sed -n 's/^CMAKE_CXX_FLAGS:STRING=//p' "$build/CMakeCache.txt")"
link_flags="$(sed -n 's/^CMAKE_EXE_LINKER_FLAGS:STRING=//p' "$build/CMakeCache.txt")"
cmake -S "$src/apps/examples/installed" -B "$work/example" -G Ninja \
  -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS="$cxx_flags" \
  -DCMAKE_EXE_LINKER_FLAGS="$link_flags" >/dev/null
cmake --build "$work/example" >"$work/example_build.txt" || { cat "$work/example_build.txt"; exit 1; }
"$prefix/bin/fieldslam" simulate --config "$src/configs/sim_canal_small.yaml" --out "$work/flight" \
  --duration 12 --no-camera >/dev/null 2>&1
"$work/example/embed_system" "$src/configs/lidar_inertial.yaml" "$work/flight" >"$work/out.txt"
# The same program built with pkg-config only.
# shellcheck disable=SC2086  # the flags are words
PKG_CONFIG_PATH="$pcdir" c++ -O1 $cxx_flags $link_flags -o "$work/embed_system_pc" \
  "$src/apps/examples/embed_system.cpp" \
  $(PKG_CONFIG_PATH="$pcdir" pkg-config --cflags --libs fieldslam)
"$work/embed_system_pc" "$src/configs/lidar_inertial.yaml" "$work/flight" >"$work/out_pc.txt"
cmp "$work/out.txt" "$work/out_pc.txt"
lines=$(wc -l <"$work/out.txt")
tracking=$(grep -c " tracking " "$work/out.txt" || true)
echo "embed_system against the installed package: $lines IMU-rate states, $tracking tracking"
# 12 s of IMU at 200 Hz, most of them after initialization.
test "$lines" -ge 2300
test "$tracking" -ge 1000
