#!/usr/bin/env bash
# Quick start, first command: installs the missing Debian packages, builds the fieldslam
# command and runs the main job on its embedded default (no download needed): `fieldslam demo`
# simulates a LiDAR + IMU + GNSS flight along a 600 m canal, runs the estimator over it as
# `fieldslam run` does and evaluates it against the simulator's ground truth (20-45 s on 2
# cores). Output in out/demo/ (override with --out DIR); other arguments go to `fieldslam demo`
# (e.g. --set sim.seed=2). FIELDSLAM_BUILD_DIR picks the build folder (default build).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh fieldslam
exec "${FIELDSLAM_BUILD_DIR:-build}/apps/fieldslam" demo "$@"
