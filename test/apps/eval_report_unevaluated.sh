#!/usr/bin/env bash
# eval_report_unevaluated.sh FIELDSLAM EVO_TEST WORK_DIR: `fieldslam eval report` on evo's test
# trajectories (../shared/data/evo_test) where one estimate cannot be evaluated: that one is
# marked with the reason in report.json/md/html and on stdout, the others are reported with
# evo's figures, and the exit code is the failed estimate's (4, bad input data). Two est.tum in
# different folders get telling default labels; --label names them; more labels than estimates
# is a usage error (2).
set -u
bin="$1"; evo="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work/rgbd" "$work/orb" "$work/late"
fail() { printf 'eval_report_unevaluated: %s\n' "$1"; [ -n "${2:-}" ] && cat "$2"; exit 1; }
gt="$evo/freiburg1_xyz-groundtruth.txt"
ln -s "$evo/freiburg1_xyz-rgbdslam.txt" "$work/rgbd/est.tum"
ln -s "$evo/freiburg1_xyz-ORB_kf_mono.txt" "$work/orb/est.tum"
# The rgbdslam trajectory 1000 s later: no stamp within 0.01 s of the reference's.
awk '/^#/ { print; next } { $1 = sprintf("%.6f", $1 + 1000); print }' \
  "$evo/freiburg1_xyz-rgbdslam.txt" > "$work/late/est.tum"

"$bin" eval report tum "$gt" "$work/rgbd/est.tum" "$work/late/est.tum" "$work/orb/est.tum" -a \
  --out "$work/report" > "$work/report.out" 2> "$work/report.err"
rc=$?
[ "$rc" -eq 4 ] || fail "exit code $rc, expected 4" "$work/report.err"
grep -q "warning: late/est: not evaluated: " "$work/report.err" || fail "no warning" "$work/report.err"
grep -q "error: 1 of 3 estimates not evaluated (late/est)" "$work/report.err" \
  || fail "no final error" "$work/report.err"
grep -q '^## late/est' "$work/report.out" || fail "stdout does not mark late/est" "$work/report.out"
grep -q '^\*\*Not evaluated:\*\* found no matching timestamps' "$work/report/report.md" \
  || fail "report.md does not mark it"
grep -q '<h2>Not evaluated</h2>' "$work/report/report.html" || fail "report.html does not mark it"
python3 - "$work/report/report.json" <<'PY' || exit 1
import json, sys
r = json.load(open(sys.argv[1]))
labels = [e["label"] for e in r["estimates"]]
assert labels == ["rgbd/est", "orb/est"], labels
# evo_ape tum ... -r trans_part -a (evo_reference_results.json)
rmse = {e["label"]: e["ape"]["stats"]["rmse"] for e in r["estimates"]}
assert abs(rmse["rgbd/est"] - 0.013470088849733684) < 1e-9, rmse
assert abs(rmse["orb/est"] - 0.02430163227762101) < 1e-9, rmse
(u,) = r["not_evaluated"]
assert u["label"] == "late/est" and u["estimate"].endswith("late/est.tum"), u
assert u["reason"].startswith("found no matching timestamps") and "0.01 s" in u["reason"], u
PY

# --label, in the order of the estimates; all evaluated: exit 0.
"$bin" eval report tum "$gt" "$work/rgbd/est.tum" "$work/orb/est.tum" -a --label rgbdslam \
  --label "ORB mono" --out "$work/labelled" > "$work/labelled.out" 2>&1 \
  || fail "labelled report failed" "$work/labelled.out"
grep -q '^| rgbdslam | 0.013470 ' "$work/labelled.out" || fail "no rgbdslam row" "$work/labelled.out"
grep -q '^| ORB mono | 0.024302 ' "$work/labelled.out" || fail "no ORB mono row" "$work/labelled.out"
"$bin" eval report tum "$gt" "$work/rgbd/est.tum" --label a --label b --out "$work/bad" \
  > "$work/bad.out" 2>&1
rc=$?
[ "$rc" -eq 2 ] || fail "two labels for one estimate: exit $rc, expected 2" "$work/bad.out"
grep -q -- "--label: 2 labels for 1 estimates" "$work/bad.out" || fail "message" "$work/bad.out"

# KITTI: a result shorter than the ground truth is marked, the full one reported.
head -n 100 "$evo/KITTI_00_ORB.txt" > "$work/orb/short.txt"
"$bin" eval report kitti "$evo/KITTI_00_gt.txt" "$evo/KITTI_00_ORB.txt" "$work/orb/short.txt" -a \
  --out "$work/kitti" > "$work/kitti.out" 2>&1
rc=$?
[ "$rc" -eq 4 ] || fail "kitti: exit code $rc, expected 4" "$work/kitti.out"
python3 - "$work/kitti/report.json" <<'PY' || exit 1
import json, sys
r = json.load(open(sys.argv[1]))
(e,) = r["estimates"]
assert e["label"] == "KITTI_00_ORB", e["label"]
# evo_ape kitti KITTI_00_gt.txt KITTI_00_ORB.txt -r trans_part -a
assert abs(e["ape"]["stats"]["rmse"] - 1.3034497145650565) < 1e-9, e["ape"]["stats"]
(u,) = r["not_evaluated"]
assert u["label"] == "short" and "100" in u["reason"] and "4541" in u["reason"], u
PY
echo "unevaluated estimates are marked, the others reported"
