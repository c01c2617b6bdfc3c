#!/usr/bin/env bash
# interrupted_work.sh FIELDSLAM SOURCE_DIR WORK_DIR: interrupted work never looks finished.
#  - `simulate` stopped by Ctrl-C exits 130 with manifest.json "interrupted"; `dataset info`
#    and `run` refuse that dataset, naming the manifest (exit 4);
#  - `simulate` into a folder holding a dataset refuses without --overwrite (exit 6);
#  - `run` stopped by Ctrl-C exits 130 and writes the estimate so far, marked interrupted in
#    manifest.json, diagnostics.json and the report; a complete run's manifest lists every file
#    with its size and CRC-32, and an earlier run's files in the folder are cleared first;
#  - `run` with a frontend whose sensor the dataset lacks warns; `run --out` at a dataset refuses.
set -u
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
fail() { echo "FAIL: $*"; exit 1; }
sim_args=(simulate --config "$src/configs/sim_canal_small.yaml" --set sim.camera.enabled=false)

# Sends SIGINT once FILE exists (the command is past its start), after DELAY more seconds.
interrupt_when() {
  local pid=$1 file=$2 delay=$3
  for _ in $(seq 1 600); do [ -e "$file" ] && break; sleep 0.05; done
  sleep "$delay"; kill -INT "$pid" 2>/dev/null
}

# 1. An interrupted simulation.
"$bin" "${sim_args[@]}" --duration 60 --out "$work/sim_cut" > "$work/sim_cut.txt" 2>&1 &
pid=$!; interrupt_when $pid "$work/sim_cut/manifest.json" 0.3; wait $pid; rc=$?
[ $rc -eq 130 ] || { cat "$work/sim_cut.txt"; fail "interrupted simulate exited $rc, not 130"; }
grep -q '"status": "interrupted"' "$work/sim_cut/manifest.json" || fail "simulate manifest not interrupted"
"$bin" dataset info --dataset "$work/sim_cut" > "$work/info_cut.txt" 2>&1; rc=$?
[ $rc -eq 4 ] || fail "dataset info of an interrupted simulation exited $rc, not 4"
grep -q "sim_cut/manifest.json: the folder is incomplete" "$work/info_cut.txt" || fail "no manifest named"
"$bin" run --config "$src/configs/sim_imu_gnss.yaml" --dataset "$work/sim_cut" --out "$work/run_cut" \
  > "$work/run_on_cut.txt" 2>&1; rc=$?
[ $rc -eq 4 ] || fail "run on an interrupted simulation exited $rc, not 4"

# 2. A complete simulation; a second one into it refuses without --overwrite.
"$bin" -q "${sim_args[@]}" --duration 30 --out "$work/sim" > "$work/sim.txt" 2>&1 || fail "simulate failed"
grep -q '"status": "complete"' "$work/sim/manifest.json" || fail "simulate manifest not complete"
"$bin" -q "${sim_args[@]}" --duration 5 --out "$work/sim" > "$work/sim_again.txt" 2>&1; rc=$?
[ $rc -eq 6 ] || fail "simulate into a dataset exited $rc, not 6"
grep -q -- "--overwrite" "$work/sim_again.txt" || fail "the refusal does not name --overwrite"

# 3. A complete run: every file in the manifest; an earlier run's stray output cleared.
mkdir -p "$work/run"; echo "stale" > "$work/run/trajectory_kitti.txt"
"$bin" run --config "$src/configs/sim_imu_gnss.yaml" --dataset "$work/sim" --out "$work/run" \
  > "$work/run.txt" 2>&1 || { cat "$work/run.txt"; fail "run failed"; }
[ ! -e "$work/run/trajectory_kitti.txt" ] || fail "an earlier run's file was left beside the new run"
python3 - "$work/run" <<'PY' || exit 1
import json, os, sys, zlib
d = sys.argv[1]
m = json.load(open(os.path.join(d, "manifest.json")))
assert m["status"] == "complete", m["status"]
names = {f["path"] for f in m["files"]}
for n in ("trajectory.tum", "config.yaml", "report.json", "diagnostics.json", "run.log"):
    assert n in names, (n, names)
for f in m["files"]:
    data = open(os.path.join(d, f["path"]), "rb").read()
    assert len(data) == f["bytes"], f
    assert "%08x" % (zlib.crc32(data) & 0xffffffff) == f["crc32"], f
PY

# 4. An interrupted run (the LiDAR-inertial estimator, slow enough to interrupt midway), into a
# folder of its own: the wait is for this run's manifest, and SIGINT reaches a background job of
# a script as ignored until the command installs its handler (a slow start-up, as under the
# sanitizers, would otherwise see step 3's manifest and lose the signal).
"$bin" run --config "$src/configs/lidar_inertial_gnss.yaml" --dataset "$work/sim" --out "$work/run4" \
  > "$work/run_int.txt" 2>&1 &
pid=$!; interrupt_when $pid "$work/run4/manifest.json" 0.5; sleep 0.05
grep -q '"status": "running"' "$work/run4/manifest.json" 2>/dev/null || true
wait $pid; rc=$?
[ $rc -eq 130 ] || { cat "$work/run_int.txt"; fail "interrupted run exited $rc, not 130"; }
grep -q '"status": "interrupted"' "$work/run4/manifest.json" || fail "run manifest not interrupted"
grep -q "INTERRUPTED" "$work/run_int.txt" || fail "the summary does not say interrupted"
test -s "$work/run4/trajectory.tum" || fail "the estimate so far was not written"
python3 - "$work/run4" <<'PY' || exit 1
import json, sys
d = json.load(open(sys.argv[1] + "/diagnostics.json"))
assert d["interrupted_at_s"] is not None, d.get("interrupted_at_s")
r = json.load(open(sys.argv[1] + "/report.json"))
assert "INTERRUPTED" in r["title"], r["title"]
PY
grep -q "interrupted (Ctrl-C)" "$work/run4/run.log" || fail "run.log does not say interrupted"

# 5. A frontend without its sensor warns; an output folder that is a dataset is refused.
"$bin" run --config "$src/configs/sim_imu_gnss.yaml" --dataset "$work/sim" --out "$work/run_noodo" \
  --set "estimator.frontends=[imu, gnss, odometry]" > "$work/run_noodo.txt" 2>&1
grep -q "has no odometry stream" "$work/run_noodo.txt" || fail "no warning for the absent odometry"
"$bin" run --config "$src/configs/lidar_only.yaml" --dataset "$work/sim" --out "$work/run_nolidar" \
  --set dataset.lidar=false > "$work/run_nolidar.txt" 2>&1
grep -q "no lidar measurement came out" "$work/run_nolidar.txt" || fail "no warning for no scans"
"$bin" run --config "$src/configs/sim_imu_gnss.yaml" --dataset "$work/sim" --out "$work/sim" \
  > "$work/run_into_data.txt" 2>&1; rc=$?
[ $rc -eq 6 ] || fail "run --out at a dataset exited $rc, not 6"
echo "interrupted work is marked and refused; complete work is listed with checksums"
