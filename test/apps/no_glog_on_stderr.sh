#!/usr/bin/env bash
# no_glog_on_stderr.sh FIELDSLAM SOURCE_DIR WORK_DIR [SCANS OTHER_SCAN]: no line of Ceres or glog
# reaches stderr in `fieldslam simulate`, `run` and `eval`, and glog writes no log file. With
# SCANS (kitti_raw_excerpt) and OTHER_SCAN (a scan from elsewhere put in as scan 15, as
# suspect_scan.sh does): the degenerate window makes Ceres' covariance warn "Jacobian matrix is
# rank deficient" through glog; the run's stderr stays clean, run.log keeps the warning at debug
# and `-v` prints it as a fieldslam debug line.
set -u
bin="$1"; src="$2"; work="$3"; scans="${4:-}"; other="${5:-}"
rm -rf "$work"; mkdir -p "$work/tmp"
# glog would put its files into TMPDIR (or /tmp): a private one shows whether it writes any.
export TMPDIR="$work/tmp"
fail() { printf 'no_glog_on_stderr: %s\n' "$1"; exit 1; }

# Lines of glog's shape ("W20261224 15:22:59.038848  2668 file.cc:647] ...") or Ceres' words.
check_stderr() {
  local name="$1" file="$2"
  if grep -Ein '^[IWEF][0-9]{4} |ceres|jacobian|rank deficient|InitGoogleLogging' "$file"; then
    fail "$name: glog/Ceres lines on stderr (above)"
  fi
}

# cmd NAME ARGS...: runs fieldslam ARGS, stdout and stderr apart; fails on a non-zero exit.
cmd() {
  local name="$1"; shift
  "$bin" "$@" > "$work/$name.out" 2> "$work/$name.err" || {
    cat "$work/$name.err"; fail "$name exited with $?"; }
  check_stderr "$name" "$work/$name.err"
}

cmd simulate --quiet simulate --config "$src/configs/sim_canal_small.yaml" --out "$work/sim" \
  --duration 8 --set sim.lidar.enabled=false --set sim.camera.enabled=false
cmd run_imu_gnss run --config "$src/configs/sim_imu_gnss.yaml" --dataset "$work/sim" \
  --out "$work/run_imu_gnss"
cmd eval_ape eval ape euroc "$work/sim/mav0/state_groundtruth_estimate0/data.csv" \
  "$work/run_imu_gnss/trajectory.tum" -a
cmd eval_report eval report euroc "$work/sim/mav0/state_groundtruth_estimate0/data.csv" \
  "$work/run_imu_gnss/trajectory.tum" --out "$work/eval_report"

if [ -n "$scans" ]; then
  mkdir -p "$work/scans"
  for f in "$scans"/*.bin; do ln -s "$f" "$work/scans/"; done
  rm "$work/scans/0000000015.bin"
  ln -s "$other" "$work/scans/0000000015.bin"
  cmd run_degenerate run --config "$src/configs/lidar_only.yaml" --dataset "$work/scans" \
    --out "$work/run_degenerate"
  grep -q '^debug: glog warning (covariance_impl.cc:[0-9]*): Jacobian matrix is rank deficient' \
    "$work/run_degenerate/run.log" || fail "run.log does not keep Ceres' rank-deficiency warning"
  "$bin" -v run --config "$src/configs/lidar_only.yaml" --dataset "$work/scans" \
    --out "$work/run_verbose" > /dev/null 2> "$work/run_verbose.err" || fail "-v run failed"
  grep -q '^fieldslam: debug: glog warning (covariance_impl.cc:[0-9]*): Jacobian matrix is rank' \
    "$work/run_verbose.err" || fail "-v does not print Ceres' warning as a debug line"
  check_stderr run_verbose <(grep -v '^fieldslam: debug: glog ' "$work/run_verbose.err")
fi

leftover=$(find "$work/tmp" -type f | head -3)
[ -z "$leftover" ] || fail "glog wrote log files: $leftover"
echo "no glog or Ceres line on stderr"
