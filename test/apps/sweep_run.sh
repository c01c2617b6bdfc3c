#!/usr/bin/env bash
# sweep_run.sh FIELDSLAM PLAN OUT: the sweep plan's 2 x 2 grid over two simulated forests and
# the KITTI 00 scans, end to end (a plan with a mistake first: refused, nothing made):
#  1. `fieldslam sweep` on the local cores: 12 rows, each with its APE / RPE, equal to the
#     run's own report.json and to a bare `fieldslam run` of the same command;
#  2. killed (SIGKILL) after some runs and resumed: only the runs without a result run again,
#     the complete ones are kept as they were, and the table equals the first;
#  3. --emit-jobs parallel run by GNU parallel, then `sweep collect`: the same metrics;
#  4. --emit-jobs slurm: the array covers every line, and each task runs; the same metrics;
#  5. a run that fails is recorded with its error, and the other runs go on;
#  6. --resume refuses a sweep whose inputs changed since it started.
set -euo pipefail
bin="$(realpath "$1")"; plan="$(realpath "$2")"; out="$3"
rm -rf "$out"; mkdir -p "$out"; out="$(realpath "$out")"
metrics() {  # the columns a deterministic run repeats: id .. kitti drift (no times, no hashes)
  python3 - "$1" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
keep = [k for k in rows[0].keys() if k not in (
    "ms_per_frame", "wall_s", "cpu_s", "peak_rss_mib", "config_sha256", "version", "git_commit")]
for r in rows:
    print(",".join(r[k] for k in keep))
PY
}

# 0. A plan with a mistake is refused before anything is made.
here="$(dirname "$(realpath "$0")")"
if "$bin" sweep --plan "$here/sweep_plans/bad_type.yaml" --out "$out/bad" 2> /dev/null; then exit 1; fi
[ ! -e "$out/bad" ]

# 1. Local.
"$bin" sweep --plan "$plan" --out "$out/local" --jobs 2 > "$out/local.txt"
python3 - "$out/local" <<'PY'
import csv, json, sys
d = sys.argv[1]
rows = list(csv.DictReader(open(d + "/results.csv")))
assert len(rows) == 12, len(rows)
assert {r["dataset"] for r in rows} == {"kitti00", "forest_sparse", "forest_dense"}
for r in rows:
    assert r["status"] == "ok" and r["exit_status"] == "0", r
    rep = json.load(open(f"{d}/runs/{r['id']}/report.json"))["estimates"][0]
    assert float(r["ape_rmse_m"]) == rep["ape"]["stats"]["rmse"], r["id"]
    assert float(r["rpe_rmse_m"]) == rep["rpe"]["stats"]["rmse"], r["id"]
    assert float(r["ms_per_frame"]) > 0 and float(r["peak_rss_mib"]) > 0
    assert len(r["config_sha256"]) == 64 and r["git_commit"]
assert len({(r["lidar.source_voxel_m"], r["backend.window_size"]) for r in rows}) == 4
m = json.load(open(d + "/sweep.json"))
assert m["machine"]["cores"] >= 1 and m["inputs"], m.keys()
html = open(d + "/results.html").read()
assert "<svg" in html and "Pareto" in html and "<script" not in html
print("local sweep: 12 rows, metrics equal to the runs' reports")
PY
# A second sweep into the same folder is refused (two sweeps never mix).
if "$bin" sweep --plan "$plan" --out "$out/local" > "$out/again.txt" 2>&1; then exit 1; fi
grep -q "already holds a sweep" "$out/again.txt"
# The same run by hand gives the same APE.
cmd=$(python3 -c "
import json, sys
r = [r for r in json.load(open(sys.argv[1]))['runs'] if r['id'] == 'kitti00-v03'][0]
print(r['command'].replace(sys.argv[2] + '/local/runs/kitti00-v03', sys.argv[2] + '/bare'))
" "$out/local/sweep.json" "$out")
eval "$cmd" > /dev/null 2>&1
python3 - "$out" <<'PY'
import csv, json, sys
d = sys.argv[1]
row = [r for r in csv.DictReader(open(d + "/local/results.csv")) if r["id"] == "kitti00-v03"][0]
bare = json.load(open(d + "/bare/report.json"))["estimates"][0]["ape"]["stats"]["rmse"]
assert float(row["ape_rmse_m"]) == bare, (row["ape_rmse_m"], bare)
print("a bare fieldslam run of kitti00-v03 gives the table's APE", bare)
PY

# 2. Killed after four runs, then resumed.
"$bin" sweep --plan "$plan" --out "$out/killed" --jobs 1 > "$out/killed.txt" 2>&1 &
pid=$!
for _ in $(seq 600); do
  [ "$(ls "$out"/killed/runs/*/exit_status 2>/dev/null | wc -l)" -ge 4 ] && break
  sleep 0.1
done
kill -9 "$pid"; wait "$pid" 2>/dev/null || true
sleep 0.5  # the killed sweep's run dies with it (PR_SET_PDEATHSIG)
done_before=$(ls "$out"/killed/runs/*/exit_status | wc -l)
[ "$done_before" -ge 4 ] && [ "$done_before" -lt 12 ]
[ ! -e "$out/killed/results.csv" ]
stat -c '%n %Y.%y' "$out"/killed/runs/*/exit_status > "$out/kept_before.txt"
"$bin" sweep --plan "$plan" --out "$out/killed" --jobs 2 --resume > "$out/resumed.txt"
grep -q "^$((12 - done_before)) runs made, $done_before complete ones kept" "$out/resumed.txt"
stat -c '%n %Y.%y' $(cut -d' ' -f1 "$out/kept_before.txt") | diff - "$out/kept_before.txt"
diff <(metrics "$out/local/results.csv") <(metrics "$out/killed/results.csv")
echo "resumed after a kill: $((12 - done_before)) runs made, $done_before kept; the same table"

# 3. GNU parallel from a root, then collect.
mkdir -p "$out/root"
"$bin" sweep --plan "$plan" --out "$out/root/par" --emit-jobs parallel --root "$out/root" \
  --program "$bin" > "$out/emit.txt"
(cd "$out/root" && parallel --will-cite -j 2 < par/prepare.txt && parallel --will-cite -j 2 < par/jobs.txt)
[ "$(wc -l < "$out/root/par/jobs.txt")" -eq 12 ]
"$bin" sweep collect "$out/root/par" > "$out/collect.txt"
diff <(metrics "$out/local/results.csv") <(metrics "$out/root/par/results.csv")
echo "GNU parallel + sweep collect: the same metrics as the local sweep"

# 4. Slurm: the array's range and each task's line.
"$bin" sweep --plan "$plan" --out "$out/root/slurm" --emit-jobs slurm --root "$out/root" \
  --program "$bin" > /dev/null
script="$out/root/slurm/jobs.slurm"
grep -q '^#SBATCH --array=1-12$' "$script"
grep -q '^#SBATCH --cpus-per-task=1$' "$script"
bash -n "$script"
(cd "$out/root" && bash slurm/prepare.txt)
# Two tasks at a time, as two nodes of the array would run them.
seq 12 | (cd "$out/root" && xargs -P 2 -I{} env SLURM_ARRAY_TASK_ID={} bash slurm/jobs.slurm)
if (cd "$out/root" && SLURM_ARRAY_TASK_ID=13 bash slurm/jobs.slurm 2> /dev/null); then exit 1; fi
"$bin" sweep collect "$out/root/slurm" > /dev/null
diff <(metrics "$out/local/results.csv") <(metrics "$out/root/slurm/results.csv")
echo "Slurm array: 12 tasks, each ran; the same metrics"

# 5. A failing run.
"$bin" sweep --plan "$here/sweep_plans/one_fails.yaml" --out "$out/fails" --jobs 1 > "$out/fails.txt" 2>&1
python3 - "$out/fails/results.csv" <<'PY'
import csv, sys
rows = {r["id"]: r for r in csv.DictReader(open(sys.argv[1]))}
bad, good = rows["kitti00-v01"], rows["kitti00-v02"]
assert bad["status"] == "failed" and bad["exit_status"] == "3", bad
assert "stereo calibration" in bad["error"], bad["error"]
assert good["status"] == "ok" and good["ms_per_frame"], good
print("a failed run recorded with its error:", bad["error"])
PY

# 6. --resume refuses inputs that changed since the sweep started.
mkdir -p "$out/edited"
cp "$(dirname "$plan")/../lidar_only.yaml" "$out/edited/base.yaml"
cat > "$out/edited/plan.yaml" <<YAML
base_config: base.yaml
datasets:
  - {name: kitti00, path: $(realpath "$(dirname "$plan")/../../../shared/data/kitti_scans")}
variants:
  - {backend.window_size: 5}
YAML
"$bin" sweep --plan "$out/edited/plan.yaml" --out "$out/edited/sweep" --jobs 1 > /dev/null
echo "# edited" >> "$out/edited/base.yaml"
if "$bin" sweep --plan "$out/edited/plan.yaml" --out "$out/edited/sweep" --resume > "$out/edited.txt" 2>&1; then exit 1; fi
grep -q "an input changed since the sweep started (.*base.yaml)" "$out/edited.txt"
echo "--resume refuses a base config edited since the start"
