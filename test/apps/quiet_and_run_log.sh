#!/usr/bin/env bash
# quiet_and_run_log.sh FIELDSLAM SOURCE_DIR WORK_DIR: `-q` prints no progress (stderr stays
# empty for a simulation and a run that go well); a run that fails after its output folder
# exists ends its run.log with the error it exits with.
set -u
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
fail() { printf 'quiet_and_run_log: %s\n' "$1"; [ -n "${2:-}" ] && cat "$2"; exit 1; }
"$bin" -q simulate --config "$src/configs/sim_canal_small.yaml" --out "$work/sim" --duration 6 \
  --set sim.lidar.enabled=false --set sim.camera.enabled=false > /dev/null 2> "$work/sim.err" \
  || fail "simulate failed" "$work/sim.err"
[ -s "$work/sim.err" ] && fail "-q simulate printed on stderr:" "$work/sim.err"
"$bin" -q run --config "$src/configs/sim_imu_gnss.yaml" --dataset "$work/sim" --out "$work/run" \
  > /dev/null 2> "$work/run.err" || fail "run failed" "$work/run.err"
[ -s "$work/run.err" ] && fail "-q run printed on stderr:" "$work/run.err"
# Without -q the progress line is there (the check above is not vacuous).
"$bin" run --config "$src/configs/sim_imu_gnss.yaml" --dataset "$work/sim" --out "$work/run" \
  > /dev/null 2> "$work/run_loud.err" || fail "run failed" "$work/run_loud.err"
grep -q '^run euroc: .*measurements' "$work/run_loud.err" || fail "no progress line" "$work/run_loud.err"

# 0.05 s of data: no pose, exit code 4, and the error as run.log's last line.
"$bin" run --config "$src/configs/sim_imu_gnss.yaml" --dataset "$work/sim" --out "$work/short" \
  --set dataset.duration_s=0.05 > /dev/null 2> "$work/short.err"
rc=$?
[ "$rc" -eq 4 ] || fail "short run: exit code $rc, expected 4" "$work/short.err"
message=$(sed -n 's/^fieldslam: error: //p' "$work/short.err")
[ -n "$message" ] || fail "no error on stderr" "$work/short.err"
[ "$(tail -n 1 "$work/short/run.log")" = "error: $message" ] \
  || fail "run.log does not end with the error '$message'" "$work/short/run.log"
echo "-q is quiet; run.log ends with the run's error"
