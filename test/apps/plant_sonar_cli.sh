#!/usr/bin/env bash
# plant_sonar_cli.sh FIELDSLAM SOURCE_DIR WORK_DIR: the path a user runs for plants, end to end:
# `fieldslam simulate` (configs/sim_field_sonar.yaml: a gantry with the sonar) -> `fieldslam
# dataset info` shows sonar0 -> `fieldslam vegetation --mode plants --dataset` (the dataset's
# poses; docs/VEGETATION.md) writes every plant output with the liquid saving, plants.geojson in
# WGS84; --trajectory with the same poses as a TUM file gives the same plants; a corrupt sonar row is refused naming file:line; a dataset without sonar0 is refused.
set -u
bin="$1"; src="$2"; work="$3"
rm -rf "$work"; mkdir -p "$work"
fail() { printf 'plant_sonar_cli: %s\n' "$1"; [ -f "$work/out.txt" ] && cat "$work/out.txt"; exit 1; }

"$bin" --quiet simulate --config "$src/configs/sim_field_sonar.yaml" --out "$work/sim" \
  > "$work/out.txt" 2>&1 || fail "simulate failed"
"$bin" dataset info --dataset "$work/sim" > "$work/out.txt" 2>&1 || fail "dataset info failed"
grep -q 'sensors: .*sonar' "$work/out.txt" || fail "dataset info does not list sonar"
grep -Eq '^  sonar: 15601 ' "$work/out.txt" || fail "dataset info sonar count"

"$bin" vegetation --mode plants --dataset "$work/sim" --out "$work/plants" > "$work/out.txt" 2>&1 \
  || fail "vegetation exited with $?"
grep -Eq 'liquid saved .*: 6[0-9]\.[0-9]+ %' "$work/out.txt" || fail "no liquid saving line"
for f in plants.csv plants.geojson plant_instances.ply spray_plan.csv plant_summary.json; do
  [ -s "$work/plants/$f" ] || fail "missing or empty output $f"
done
head -1 "$work/plants/spray_plan.csv" | grep -qx 'time_s,valve,state,along_m' || fail "spray_plan.csv header"
grep -q '"liquid_saving_percent": 6[0-9]\.' "$work/plants/plant_summary.json" || fail "summary saving"
crops=$(grep -c ',crop,' "$work/plants/plants.csv")
[ "$crops" -ge 42 ] || fail "only $crops crops in plants.csv"
grep -q -- '-7\.91' "$work/plants/plants.geojson" || fail "plants.geojson not in WGS84"
# The same poses given as a trajectory file (as a run's trajectory.tum is): the same plants.
"$bin" --quiet vegetation --mode plants --dataset "$work/sim" --trajectory "$work/sim/groundtruth.tum" \
  --out "$work/plants_tum" > "$work/out.txt" 2>&1 || fail "vegetation --trajectory exited with $?"
cmp -s <(cut -d, -f1-5 "$work/plants/plants.csv") <(cut -d, -f1-5 "$work/plants_tum/plants.csv") \
  || fail "--trajectory groundtruth.tum gives other plants than the dataset's ground truth"

# A corrupt row: the error names the file and its line.
cp -r "$work/sim" "$work/bad"
sed -i '5s/.*/1700000000000000000,abc,1,0.3/' "$work/bad/mav0/sonar0/data.csv"
"$bin" vegetation --mode plants --dataset "$work/bad" --out "$work/bad_out" > "$work/out.txt" 2>&1 \
  && fail "a corrupt sonar row was accepted"
grep -q 'sonar0/data.csv:5' "$work/out.txt" || fail "the error does not name data.csv:5"
# No sonar0: refused with a message naming it.
rm -rf "$work/bad/mav0/sonar0"
"$bin" vegetation --mode plants --dataset "$work/bad" --out "$work/bad_out" > "$work/out.txt" 2>&1 \
  && fail "a dataset without sonar0 was accepted"
grep -q 'sonar0' "$work/out.txt" || fail "the error does not name sonar0"
echo "plant_sonar_cli: ok ($crops crops)"
