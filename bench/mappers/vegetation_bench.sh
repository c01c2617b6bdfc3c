#!/usr/bin/env bash
# `fieldslam vegetation` (trees) on the 1.5 M-point terrestrial pine plot, end to end on one
# core (read, terrain layer, tree stage, write): wall time and peak RSS per run, and the tree
# count (docs/VEGETATION.md; the issue's bound: <= 15 s).
#   bench/mappers/vegetation_bench.sh BUILD_DIR [RUNS] [CLOUD]
set -eu
build="${1:?usage: vegetation_bench.sh BUILD_DIR [RUNS] [CLOUD]}"; runs="${2:-3}"
src="$(cd "$(dirname "$0")/../.." && pwd)"
cloud="${3:-$src/../shared/data/terrain/forest_plot/LPine1_demo.ply}"
[ -f "$cloud" ] || { echo "no cloud: $cloud" >&2; exit 2; }
bin="$build/apps/fieldslam"
out="${TMPDIR:-/tmp}/fieldslam_vegetation_bench"
printf 'run  wall_s  peak_rss_mb  trees\n'
for i in $(seq "$runs"); do
  log="$out.time.log"
  taskset -c 0 /usr/bin/time -v "$bin" --quiet vegetation --cloud "$cloud" \
    --config "$src/configs/vegetation_forest_tls.yaml" --out "$out" > /dev/null 2> "$log"
  wall=$(sed -n 's/.*Elapsed (wall clock) time (h:mm:ss or m:ss): //p' "$log" |
         awk -F: '{ s = 0; for (k = 1; k <= NF; ++k) s = s * 60 + $k; print s }')
  rss=$(sed -n 's/.*Maximum resident set size (kbytes): //p' "$log")
  trees=$(($(wc -l < "$out/trees.csv") - 1))
  printf '%s    %s    %s    %s\n' "$i" "$wall" "$((rss / 1024))" "$trees"
done
