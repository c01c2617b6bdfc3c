#!/usr/bin/env bash
# Builds the whole suite with AddressSanitizer + UndefinedBehaviorSanitizer (gcc, RelWithDebInfo,
# in ./build-asan) and runs it through ctest. Any sanitizer report fails the test that made it
# (halt_on_error; UBSan reports are errors too); leaks are reported at exit.
#   scripts/sanitize.sh                  # every test
#   scripts/sanitize.sh -L unit          # extra arguments go to ctest (a label, -R regex, ...)
# Under the sanitizers the suite runs about ten times slower, a simulated flight up to 15 times
# (the forest lap's flights: 2965 s): every test's timeout is multiplied by 15
# (FIELDSLAM_TEST_TIMEOUT_SCALE, test/CMakeLists.txt). A whole run takes both cores about two
# hours (docs/experiments.md, 2026-12-25). To rerun failed tests, name them (-R): ctest's
# --rerun-failed goes by test number, which a test added in between shifts.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install_deps.sh
BUILD_DIR="${FIELDSLAM_ASAN_BUILD_DIR:-build-asan}"
JOBS="${FIELDSLAM_JOBS:-$(nproc)}"
# GCC's -Wmaybe-uninitialized gives false positives under the sanitizers' instrumentation (in
# libstdc++'s std::function inside std::regex, test/eval), which -Werror would turn into a
# failed build; the sanitizers themselves catch real uses of uninitialized values.
FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined"
FLAGS="$FLAGS -Wno-maybe-uninitialized"
GENERATOR=()
if [ ! -f "$BUILD_DIR/CMakeCache.txt" ] && command -v ninja >/dev/null 2>&1; then
  GENERATOR=(-G Ninja)
fi
# Configured every time (cheap when nothing changed), so that a change of the flags above reaches
# an existing build folder.
cmake -S . -B "$BUILD_DIR" "${GENERATOR[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$FLAGS" -DCMAKE_C_FLAGS="$FLAGS" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DFIELDSLAM_TEST_TIMEOUT_SCALE=15 >/dev/null
cmake --build "$BUILD_DIR" --parallel "$JOBS"
export ASAN_OPTIONS="${ASAN_OPTIONS:-halt_on_error=1:detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:print_stacktrace=1}"
exec ctest --test-dir "$BUILD_DIR" --output-on-failure --parallel "$JOBS" --timeout 4500 "$@"
