#!/usr/bin/env bash
# Quick start, second command: installs the missing Debian packages, builds everything and
# runs the whole test suite through ctest. Tests that need ../shared/data skip when it is
# absent (and fail under CI=true, where it must be present).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
scripts/build.sh
# Every parser's libFuzzer target replays its regressions and fuzzes its corpus for a second
# (docs/FUZZING.md; a finding fails the run).
scripts/fuzz.sh --seconds 1
exec ctest --test-dir "${FIELDSLAM_BUILD_DIR:-build}" --output-on-failure \
  --parallel "${FIELDSLAM_JOBS:-$(nproc)}" --timeout 600
