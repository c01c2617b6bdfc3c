#!/usr/bin/env bash
# suspect_scan.sh FIELDSLAM SCANS OTHER_SCAN CONFIG OUT: a real scan folder with scan 15
# replaced by a scan recorded elsewhere (another KITTI drive): `fieldslam run` flags it in
# the log (naming its stamp) and in diagnostics.json (suspect_scans and its time), and the
# trajectory goes on past it.
set -eu
bin="$1"; scans="$2"; other="$3"; config="$4"; out="$5"
rm -rf "$out"; mkdir -p "$out/scans"
for f in "$scans"/*.bin; do ln -s "$f" "$out/scans/"; done
rm "$out/scans/0000000015.bin"
ln -s "$other" "$out/scans/0000000015.bin"
"$bin" run --config "$config" --dataset "$out/scans" --out "$out/run" > "$out/run.txt" 2>&1
grep -q "lidar scan at 1500000000 ns: suspect registration" "$out/run/run.log"
grep -q "suspect registration" "$out/run.txt"
python3 - "$out/run/diagnostics.json" "$out/run/trajectory.tum" <<'PY'
import json, sys
lidar = dict(json.load(open(sys.argv[1]))["modules"]["lidar"])
assert lidar.get("suspect_scans", 0) >= 1, lidar
assert abs(lidar["first_suspect_t_s"] - 1.5) < 1e-9, lidar
rows = [l for l in open(sys.argv[2]) if l.strip() and not l.startswith("#")]
assert len(rows) == 30, len(rows)
PY
echo "the scan from elsewhere is flagged in run.log and diagnostics.json"
