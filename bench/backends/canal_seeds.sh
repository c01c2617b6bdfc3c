#!/usr/bin/env bash
# LiDAR-inertial odometry without GNSS over many simulated canal flights: for each seed in
# FIRST..LAST, `fieldslam simulate` a flight of SIM_CONFIG (no camera) and `fieldslam run` it with
# configs/lidar_inertial_canal.yaml; prints per-seed APE (SE(3)-aligned rmse) and KITTI drift, then
# their mean and worst. The command behind the canal figures of bench/BENCHMARK.md and
# docs/LIDAR_CANAL.md.
#
#   bench/backends/canal_seeds.sh SIM_CONFIG [LAST_SEED [FIRST_SEED]] [-- KEY=VALUE ...]
#   bench/backends/canal_seeds.sh configs/sim_canal_small.yaml 16
#   bench/backends/canal_seeds.sh configs/sim_canal.yaml 16 1 -- sim.duration_s=150
#
# Arguments after `--` are `--set` overrides: `sim.*` keys go to the simulator, the others to the
# run. Environment: FIELDSLAM (the binary; build/apps/fieldslam), WORK (scratch folder; a fresh
# temporary one, removed at the end), RUN_CONFIG (configs/lidar_inertial_canal.yaml).
set -euo pipefail

root="$(cd "$(dirname "$0")/../.." && pwd)"
sim_config="${1:?usage: canal_seeds.sh SIM_CONFIG [LAST_SEED [FIRST_SEED]] [-- KEY=VALUE ...]}"
shift
last=16
first=1
if [[ $# -gt 0 && "$1" != "--" ]]; then last="$1"; shift; fi
if [[ $# -gt 0 && "$1" != "--" ]]; then first="$1"; shift; fi
[[ $# -gt 0 && "$1" == "--" ]] && shift
sim_sets=()
run_sets=()
for kv in "$@"; do
  if [[ "$kv" == sim.* ]]; then sim_sets+=(--set "$kv"); else run_sets+=(--set "$kv"); fi
done

fieldslam="${FIELDSLAM:-$root/build/apps/fieldslam}"
run_config="${RUN_CONFIG:-$root/configs/lidar_inertial_canal.yaml}"
if [[ -n "${WORK:-}" ]]; then
  work="$WORK"
  mkdir -p "$work"
else
  work="$(mktemp -d /tmp/canal_seeds.XXXXXX)"
  trap 'rm -rf "$work"' EXIT
fi

printf '# %s, %s, no GNSS; seeds %d..%d %s\n' "$(basename "$sim_config")" \
  "$(basename "$run_config")" "$first" "$last" "$*"
printf '%-5s %9s %9s %9s %9s\n' seed ape_m max_m drift_% path_m
results="$work/results.txt"
: >"$results"
for seed in $(seq "$first" "$last"); do
  data="$work/sim_$seed"
  out="$work/run_$seed"
  log="$work/seed_$seed.log"
  # The run's warnings (degenerate stretches, loop closures) go to the log, shown on failure.
  if ! nice "$fieldslam" -q simulate --config "$sim_config" --out "$data" --set "sim.seed=$seed" \
         --set sim.camera.enabled=false ${sim_sets[@]+"${sim_sets[@]}"} >"$log" 2>&1 ||
     ! nice "$fieldslam" -q run --config "$run_config" --dataset "$data" --out "$out" \
         ${run_sets[@]+"${run_sets[@]}"} >>"$log" 2>&1; then
    cat "$log" >&2
    exit 1
  fi
  jq -r --arg seed "$seed" '.estimates[0] | [$seed, .ape.stats.rmse, .ape.stats.max,
      .kitti_drift.t_drift_percent, .ape.reference_path_length_m] | @tsv' \
    "$out/report.json" | tee -a "$results" |
    awk '{printf "%-5s %9.3f %9.3f %9.3f %9.1f\n", $1, $2, $3, $4, $5}'
  rm -rf "$data" "$out" "$log"
done
awk '{ape += $2; drift += $4; n++; if ($2 > wa) {wa = $2; sa = $1} if ($4 > wd) {wd = $4; sd = $1}}
  END {printf "mean  APE %.3f m, drift %.3f %%; worst APE %.3f m (seed %s), drift %.3f %% (seed %s); %d seeds\n",
       ape / n, drift / n, wa, sa, wd, sd, n}' "$results"
