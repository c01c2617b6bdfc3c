#!/usr/bin/env bash
# The fast-turn flight end to end, as a user runs it: for each seed in FIRST..LAST, `fieldslam
# simulate` a 24 s forest flight whose heading swings by 130 deg every 4 s (up to 102 deg/s) with
# an OS0-like 64-ring LiDAR (90 deg vertical field) at 10 Hz, keeps every fifth sweep (2 Hz, up to
# 50 deg between scans, as a 10 Hz recording read at a fifth of its rate), runs it with
# configs/lidar_only.yaml and prints the per-step error against the ground truth (`fieldslam eval
# rpe`, one frame apart: median and max) and how many steps exceed 5 cm. The command behind the
# fast-turn figures of docs/LIDAR.md (the same flights as test/frontends/lidar/sim_fast_turn_test.cpp,
# longer).
#
#   bench/lidar/fast_turn_seeds.sh [FIRST-LAST] [KEY=VALUE ...]
#   bench/lidar/fast_turn_seeds.sh 1-5
#   bench/lidar/fast_turn_seeds.sh 1-5 lidar.deskew_gap_velocity_weight=0
#
# KEY=VALUE arguments are `--set` overrides of the run. Environment: FIELDSLAM (the binary;
# build/apps/fieldslam), WORK (scratch folder; a fresh temporary one, removed at the end).
set -euo pipefail

root="$(cd "$(dirname "$0")/../.." && pwd)"
seeds="${1:-1-3}"
[[ "$seeds" =~ ^[0-9]+-[0-9]+$ ]] || { echo "fast_turn_seeds.sh: seeds as FIRST-LAST, e.g. 1-5" >&2; exit 2; }
shift $(( $# > 0 ? 1 : 0 ))
run_sets=()
for kv in "$@"; do run_sets+=(--set "$kv"); done
fieldslam="${FIELDSLAM:-$root/build/apps/fieldslam}"
[[ -x "$fieldslam" ]] || { echo "fast_turn_seeds.sh: no binary at $fieldslam (build first)" >&2; exit 2; }
work="${WORK:-$(mktemp -d)}"
mkdir -p "$work"
[[ -n "${WORK:-}" ]] || trap 'rm -rf "$work"' EXIT

printf '%-5s %8s %10s %10s %8s\n' seed steps median_m max_m over_5cm
for seed in $(seq "${seeds%-*}" "${seeds#*-}"); do
  data="$work/flight_$seed"
  rm -rf "$data" "$data.run"
  "$fieldslam" -q simulate --config "$root/configs/sim_forest.yaml" --out "$data" \
    --set sim.seed="$seed" --set sim.duration_s=24 --set sim.camera.enabled=false \
    --set sim.gnss.enabled=false --set sim.imu.enabled=false \
    --set sim.output.write_point_labels=false --set sim.trajectory.still_start_s=1 \
    --set sim.trajectory.yaw_swing_deg=130 --set sim.trajectory.yaw_swing_period_s=4 \
    --set sim.lidar.rings=64 --set sim.lidar.min_elevation_deg=-45 \
    --set sim.lidar.max_elevation_deg=45 --set sim.lidar.azimuth_step_deg=0.35 > /dev/null
  # Keep every fifth sweep: the rows 0, 5, 10, ... of data.csv and their files.
  csv="$data/mav0/lidar0/data.csv"
  awk -F, 'NR > 1 && (NR - 2) % 5 != 0 { gsub(/[ \r]/, "", $2); print $2 }' "$csv" |
    while read -r file; do rm -f "$data/mav0/lidar0/data/$file"; done
  awk 'NR == 1 || (NR - 2) % 5 == 0' "$csv" > "$csv.kept"
  mv "$csv.kept" "$csv"
  "$fieldslam" -q run --config "$root/configs/lidar_only.yaml" --dataset "$data" \
    --out "$data.run" "${run_sets[@]}" > "$data.run.log" 2>&1 ||
    { echo "seed $seed: fieldslam run failed (log: $data.run.log)" >&2; exit 1; }
  "$fieldslam" -q eval rpe tum "$data/groundtruth.tum" "$data.run/trajectory.tum" --delta 1 \
    --delta_unit f --save_results "$data.rpe.json" > /dev/null
  python3 - "$seed" "$data.rpe.json" <<'EOF'
import json, sys
result = json.load(open(sys.argv[2]))
errors = result["error_array"]
stats = result["stats"]
over = sum(1 for e in errors if e > 0.05)
print(f"{sys.argv[1]:<5} {stats['count']:8.0f} {stats['median']:10.4f} {stats['max']:10.4f} {over:8d}")
EOF
done
