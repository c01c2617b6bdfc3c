#!/usr/bin/env bash
# localize_run.sh FIELDSLAM DATASET CONFIG OUT FRAMES: `fieldslam run` builds a map of the
# dataset (map.fsmap), then a second run localizes the same data on it (estimator.mode
# localize, found by the search over the whole map: the LiDAR's global search, the stereo's bag
# of words): it succeeds, says so in run.log, leaves the map as it was, and puts each of the
# FRAMES frames within 5 cm of the mapping run.
set -eu
bin="$1"; data="$2"; config="$3"; out="$4"; frames="$5"
rm -rf "$out"; mkdir -p "$out"
"$bin" run --config "$config" --dataset "$data" --out "$out/map" > "$out/map.txt" 2>&1
"$bin" run --config "$config" --dataset "$data" --out "$out/localize" \
  --set estimator.mode=localize --set estimator.map="$out/map/map.fsmap" > "$out/localize.txt" 2>&1
grep -q "localizing on $out/map/map.fsmap" "$out/localize/run.log"
grep -Eq "found in the map at .* from the (global|bag-of-words) search" "$out/localize/run.log"
cmp "$out/map/map.fsmap" "$out/localize/map.fsmap"
paste -d ' ' <(grep -v '^#' "$out/map/trajectory.tum") <(grep -v '^#' "$out/localize/trajectory.tum") |
  awk -v frames="$frames" '
  { d = sqrt(($2 - $10)^2 + ($3 - $11)^2 + ($4 - $12)^2); if (d > worst) worst = d; n++ }
  END { printf "%d frames, worst %.4f m from the mapping run\n", n, worst;
        exit (n == frames && worst < 0.05) ? 0 : 1 }'
