#!/usr/bin/env bash
# Speed of the terrain layer on one core (docs/TERRAIN.md, bench/BENCHMARK.md "Terrain"):
#  1. `fieldslam terrain` end to end (read, compute, write every output) on the 1.5 M-point pine
#     plot with configs/terrain_forest_tls.yaml under `taskset -c 0` and `/usr/bin/time -v`: wall
#     time (target <= 10 s), peak RSS, and the stage times of terrain_summary.json;
#  2. the Cloth Simulation Filter alone (csf_time_s of terrain_summary.json, the library's own
#     clock around ClothSimulationFilter) per million points, on the plot and on a synthetic
#     1 M-point, 100 x 100 m cloud (rolling ground, 10 % of the points on boxes) at the default
#     0.5 m cloth and at 0.2 m.
#
#   bench/mappers/terrain_bench.sh [BUILD_DIR] [RUNS]
#
# BUILD_DIR defaults to build/; RUNS (default 3) repeats each measurement and prints every run.
# Environment: CLOUD (the plot; ../shared/data/terrain/forest_plot/LPine1_demo.ply), WORK
# (scratch folder; a fresh temporary one, removed at the end), CPU (the core; 0).
set -euo pipefail

root="$(cd "$(dirname "$0")/../.." && pwd)"
build="${1:-$root/build}"
runs="${2:-3}"
bin="$build/apps/fieldslam"
cloud="${CLOUD:-$root/../shared/data/terrain/forest_plot/LPine1_demo.ply}"
cpu="${CPU:-0}"
[[ -x "$bin" ]] || { echo "terrain_bench: no $bin (build the fieldslam target)" >&2; exit 2; }
[[ -f "$cloud" ]] || { echo "terrain_bench: no $cloud (../shared/data/terrain)" >&2; exit 2; }
[[ -x /usr/bin/time ]] || { echo "terrain_bench: needs /usr/bin/time (Debian: time)" >&2; exit 2; }
if [[ -n "${WORK:-}" ]]; then
  work="$WORK"
  mkdir -p "$work"
else
  work="$(mktemp -d "${TMPDIR:-/tmp}/fieldslam_terrain_bench.XXXXXX")"
  trap 'rm -rf "$work"' EXIT
fi

# summary.json -> "points csf_s sor_s rasters_s mesh_s traversability_s"
stages() {
  python3 - "$1" <<'PY'
import json, sys
f = json.load(open(sys.argv[1]))["figures"]
print(" ".join("%g" % f[k]["value"] for k in
               ("points", "csf_time_s", "sor_time_s", "rasters_time_s", "mesh_time_s",
                "traversability_time_s")))
PY
}

# time -v log -> "wall_s peak_rss_mb"
wall_rss() {
  python3 - "$1" <<'PY'
import sys
wall = rss = None
for line in open(sys.argv[1]):
    line = line.strip()
    if line.startswith("Elapsed (wall clock) time"):
        t = line.rsplit(" ", 1)[1].split(":")
        wall = sum(float(v) * 60 ** i for i, v in enumerate(reversed(t)))
    elif line.startswith("Maximum resident set size (kbytes)"):
        rss = int(line.rsplit(" ", 1)[1]) / 1024.0
print("%.2f %.0f" % (wall, rss))
PY
}

# The synthetic cloud: 1 M points over 100 x 100 m, written once as binary PLY.
synthetic="$work/synthetic_1m.ply"
python3 - "$synthetic" <<'PY'
import math, random, struct, sys
random.seed(7)
n = 1_000_000
with open(sys.argv[1], "wb") as f:
    f.write(b"ply\nformat binary_little_endian 1.0\nelement vertex %d\n" % n)
    f.write(b"property float x\nproperty float y\nproperty float z\nend_header\n")
    out = bytearray()
    for i in range(n):
        x, y = random.uniform(0, 100), random.uniform(0, 100)
        z = 2.0 * math.sin(x / 15.0) * math.cos(y / 20.0) + random.gauss(0, 0.02)
        if i % 10 == 0:  # boxes of 1-3 m on a 10 m lattice
            x = 10.0 * round(x / 10.0) + random.uniform(-1, 1)
            y = 10.0 * round(y / 10.0) + random.uniform(-1, 1)
            z = 2.0 * math.sin(x / 15.0) * math.cos(y / 20.0) + random.uniform(0, 1 + (i % 3))
        out += struct.pack("<fff", x, y, z)
    f.write(out)
PY

echo "# fieldslam terrain end to end, one core (taskset -c $cpu), $(basename "$cloud")"
echo "run  wall_s  peak_rss_MB  points  csf_s  sor_s  rasters_s  mesh_s  traversability_s  csf_s_per_M"
for i in $(seq "$runs"); do
  out="$work/forest_$i"
  taskset -c "$cpu" /usr/bin/time -v "$bin" --quiet terrain --cloud "$cloud" \
    --config "$root/configs/terrain_forest_tls.yaml" --out "$out" > "$work/forest_$i.log" 2>&1 ||
    { cat "$work/forest_$i.log" >&2; exit 1; }
  read -r pts csf sor ras mesh trav <<< "$(stages "$out/terrain_summary.json")"
  printf '%s    %s  %s  %s\n' "$i" "$(wall_rss "$work/forest_$i.log")" \
    "$pts $csf $sor $ras $mesh $trav" "$(python3 -c "print('%.4f' % ($csf / ($pts / 1e6)))")"
  rm -rf "$out"
done

echo "# Cloth Simulation Filter alone (csf_time_s), synthetic 1 M points, 100 x 100 m, one core"
echo "run  cloth_m  particles  steps  csf_s  csf_s_per_M  wall_s_end_to_end"
for i in $(seq "$runs"); do
  for res in 0.5 0.2; do
    out="$work/synthetic_$i"
    taskset -c "$cpu" /usr/bin/time -v "$bin" --quiet terrain --cloud "$synthetic" \
      --set terrain.sor.enabled=false --set terrain.csf.cloth_resolution="$res" \
      --set terrain.write_ply=false --set terrain.write_mesh=false --out "$out" \
      > "$work/synthetic.log" 2>&1 || { cat "$work/synthetic.log" >&2; exit 1; }
    python3 - "$out/terrain_summary.json" "$res" "$i" "$(wall_rss "$work/synthetic.log")" <<'PY'
import json, math, sys
f = json.load(open(sys.argv[1]))["figures"]
res = float(sys.argv[2])
particles = (math.ceil(100 / res) + 5) ** 2
pts, csf = f["points"]["value"], f["csf_time_s"]["value"]
print("%s    %.1f      %d     %d    %.3f  %.3f        %s" % (
    sys.argv[3], res, particles, f["csf_iterations"]["value"], csf, csf / (pts / 1e6),
    sys.argv[4].split()[0]))
PY
    rm -rf "$out"
  done
done
