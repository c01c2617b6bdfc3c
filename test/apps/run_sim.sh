#!/usr/bin/env bash
# run_sim.sh FIELDSLAM SOURCE_DIR WORK_DIR: end-to-end `fieldslam run` on a small simulated
# flight (configs/sim_canal_small.yaml, 40 s, IMU + GNSS only) with configs/sim_imu_gnss.yaml.
# Passes when the run exits 0, prints an APE line and writes every output file, and a second
# run from the written config.yaml reproduces trajectory.tum exactly.
set -u
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
fail() { printf 'run_sim: %s\n' "$1"; [ -f "$work/run.out" ] && cat "$work/run.out"; exit 1; }

"$bin" --quiet simulate --config "$src/configs/sim_canal_small.yaml" --out "$work/dataset" \
  --duration 40 --set sim.lidar.enabled=false --set sim.camera.enabled=false \
  > "$work/simulate.out" 2>&1 || { cat "$work/simulate.out"; fail "simulate failed"; }

"$bin" run --config "$src/configs/sim_imu_gnss.yaml" --dataset "$work/dataset" \
  --out "$work/run" > "$work/run.out" 2>&1 || fail "run exited with $?"
cat "$work/run.out"

grep -Eq 'APE \(SE\(3\)-aligned\) rmse [0-9.]+ m' "$work/run.out" || fail "no APE line"
for f in trajectory.tum trajectory_enu.tum trajectory_wgs84.csv trajectory_utm.csv config.yaml \
         timing.json diagnostics.json report.json report.md report.html run.log; do
  [ -s "$work/run/$f" ] || fail "missing or empty output $f"
done
[ -e "$work/run/trajectory_kitti.txt" ] && fail "trajectory_kitti.txt written for a non-KITTI dataset"
ls "$work/run" | grep -q '\.tmp-' && fail "temporary files left behind"
head -1 "$work/run/trajectory_wgs84.csv" | grep -qx 'stamp_s,latitude_deg,longitude_deg,altitude_m' \
  || fail "trajectory_wgs84.csv header"
head -1 "$work/run/trajectory_utm.csv" | grep -qx 'stamp_s,zone,hemisphere,easting_m,northing_m,altitude_m' \
  || fail "trajectory_utm.csv header"
# Every TUM row has 8 columns; the WGS84 csv has one row per TUM pose.
awk '!/^#/ && NF != 8 { exit 1 }' "$work/run/trajectory.tum" || fail "trajectory.tum rows"
poses=$(grep -vc '^#' "$work/run/trajectory.tum")
rows=$(($(wc -l < "$work/run/trajectory_wgs84.csv") - 1))
[ "$poses" -gt 10 ] || fail "only $poses poses"
[ "$poses" -eq "$rows" ] || fail "$poses TUM poses but $rows WGS84 rows"
grep -q '"peak_rss_mib"' "$work/run/timing.json" || fail "timing.json lacks peak_rss_mib"
grep -q '"ms_per_item"' "$work/run/timing.json" || fail "timing.json lacks ms_per_item"
# The resolved config loads strictly again, and running from it gives the same trajectory bit
# for bit (runs are deterministic).
"$bin" config --check "$work/run/config.yaml" > /dev/null 2>&1 || fail "config.yaml does not load"
"$bin" --quiet run --config "$work/run/config.yaml" --dataset "$work/dataset" --out "$work/again" \
  > "$work/again.out" 2>&1 || { cat "$work/again.out"; fail "second run failed"; }
cmp -s "$work/run/trajectory.tum" "$work/again/trajectory.tum" || fail "second run differs"
exit 0
