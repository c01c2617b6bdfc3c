#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang-14, ASan + UBSan, a separate CMake project in
# build-fuzz/) and runs each on its seed corpus (docs/FUZZING.md).
#   scripts/fuzz.sh [--seconds N | --runs N] [--jobs N] [TARGET...]
# Default: every target for 2 s. TARGET is a name of fuzz/targets/ (pcd, rosbag, ...). New inputs
# go to build-fuzz/corpus/<target>/ (fuzz/corpus/ and fuzz/regressions/ are only read); a crash
# leaves its input in build-fuzz/artifacts/<target>/ and makes the script fail.
# FIELDSLAM_BUILD_LOCK=<file> takes that lock around the build (machines shared by builds).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=${FIELDSLAM_FUZZ_BUILD_DIR:-$root/build-fuzz}
limit=(-max_total_time=2)
jobs=${FIELDSLAM_JOBS:-$(nproc)}
targets=()
while [[ $# -gt 0 ]]; do
  case $1 in
    --seconds) limit=(-max_total_time="$2"); shift 2 ;;
    --runs) limit=(-runs="$2"); shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -h|--help) sed -n 2,8p "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) targets+=("$1"); shift ;;
  esac
done
if [[ ${#targets[@]} -eq 0 ]]; then
  for f in fuzz/targets/*.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi
for t in "${targets[@]}"; do
  [[ -f fuzz/targets/$t.cpp ]] || { echo "fuzz.sh: no target '$t' in fuzz/targets/" >&2; exit 2; }
done

cxx=$(command -v clang++-14 || true)
if [[ -z $cxx ]] || ! compgen -G '/usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a' \
    >/dev/null; then
  echo "fuzz.sh: needs clang-14 and libFuzzer: apt-get install -y clang-14 libfuzzer-14-dev" >&2
  exit 1
fi

lock=()
[[ -n ${FIELDSLAM_BUILD_LOCK:-} ]] && lock=(flock "$FIELDSLAM_BUILD_LOCK")
start=$SECONDS
if [[ ! -f $build/build.ninja ]]; then
  "${lock[@]}" cmake -S fuzz -B "$build" -G Ninja -DCMAKE_CXX_COMPILER="$cxx" >/dev/null
fi
"${lock[@]}" nice ninja -C "$build" -j "$jobs" "${targets[@]/#/fuzz_}" >"$build/build.log" ||
  { tail -40 "$build/build.log" >&2; exit 1; }
echo "fuzz.sh: built ${#targets[@]} targets in $((SECONDS - start)) s"

failed=()
for t in "${targets[@]}"; do
  mkdir -p "$build/corpus/$t" "$build/artifacts/$t"
  log=$build/artifacts/$t/last_run.log
  t0=$SECONDS
  # Inputs that once crashed a target (fuzz/regressions/) are replayed first, every run.
  regressions=()
  [[ -d fuzz/regressions/$t ]] && regressions=("fuzz/regressions/$t")
  # -rss_limit_mb: an input of a few KB that asks for gigabytes is a bug, not a big dataset.
  # ASan keeps the last 16 MB freed in quarantine (not 256) and 10 frames of allocation stacks
  # (not 30): use-after-free within an input is still caught, the YAML targets run 1.4x faster
  # at a quarter of the RSS. ASAN_OPTIONS from the environment come last and win.
  if ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=0:quarantine_size_mb=16:malloc_context_size=10${ASAN_OPTIONS:+:$ASAN_OPTIONS} \
     UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
     "$build/fuzz_$t" "${limit[@]}" -seed="${FIELDSLAM_FUZZ_SEED:-1}" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$build/artifacts/$t/" "$build/corpus/$t" "fuzz/corpus/$t" "${regressions[@]}" \
       >"$log" 2>&1; then
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log")
    cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1)
    printf 'fuzz.sh: %-18s ok   %9s execs  %-10s %3d s\n' "$t" "$execs" "$cov" $((SECONDS - t0))
  else
    failed+=("$t")
    printf 'fuzz.sh: %-18s FAIL (input and log in %s)\n' "$t" "$build/artifacts/$t/"
    grep -m1 -E 'ERROR|==[0-9]+==|runtime error|terminate' "$log" >&2 || tail -5 "$log" >&2
  fi
done
echo "fuzz.sh: ${#targets[@]} targets in $((SECONDS - start)) s"
if [[ ${#failed[@]} -gt 0 ]]; then
  echo "fuzz.sh: FAILED: ${failed[*]}" >&2
  exit 1
fi
