#!/usr/bin/env bash
# kitti00_gps_run.sh FIELDSLAM CONFIG DATASET OUT: the README's GNSS fusion run on real data.
# The KITTI 00 ORB-SLAM trajectory (evo's test data) as odometry plus the drive's real GPS
# log, as `fieldslam run` takes them (dataset.format: odometry): every output is written, the
# fused APE against the KITTI ground truth is reported and beats the odometry alone (1.30 m)
# and the GPS alone (0.67 m), within the issue's 0.40 m (the weights of odometry and GPS
# estimated from the data: backend.variance_components), and the receiver clock offset is found.
set -eu
bin="$1"; config="$2"; dataset="$3"; out="$4"
rm -rf "$out"
"$bin" run --config "$config" --dataset "$dataset" --out "$out" > "$out.txt" 2>&1
for f in trajectory.tum trajectory_enu.tum report.json report.html diagnostics.json run.log; do
  test -s "$out/$f" || { echo "missing $out/$f"; exit 1; }
done
grep -q "APE (SE(3)-aligned) rmse" "$out.txt"
python3 - "$out/report.json" "$out/diagnostics.json" <<'PY'
import json, sys
e = json.load(open(sys.argv[1]))["estimates"][0]
ape = e["ape"]["stats"]["rmse"]
assert e["ape"]["ref_name"].endswith("kitti_gt/poses/00.txt"), e["ape"]["ref_name"]
assert len(e["ape"]["error_array"]) == 4541, len(e["ape"]["error_array"])
d = json.load(open(sys.argv[2]))
offset = d["geo_alignment"]["time_offset_s"]
gnss = dict(d["modules"]["gnss"])
print(f"KITTI 00 ORB + GPS fused APE {ape:.3f} m, clock offset {offset:.3f} s, "
      f"{gnss['accepted']:.0f} of {gnss['fixes']:.0f} fixes accepted")
assert ape <= 0.40, ape
assert abs(offset + 0.46) < 0.1, offset
assert gnss["fixes"] == 470, gnss
backend = dict(d["modules"]["backend"])
assert backend.get("variance_components_converged", 0) == 1, backend
PY
