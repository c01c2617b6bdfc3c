#!/usr/bin/env bash
# map_layers.sh FIELDSLAM KITTI_SCANS CONFIG OUT: a `fieldslam run` with the point_map mapper
# leaves its layers inside map.fsmap; `fieldslam map MAP --layers DIR` lists them and writes
# them back out byte for byte; a file that is not a map is refused naming it.
set -eu
bin="$1"; data="$2"; config="$3"; out="$4"
rm -rf "$out"; mkdir -p "$out"
"$bin" run --config "$config" --dataset "$data" --out "$out/run" \
  --set 'mapping.mappers=[point_map]' > "$out/run.txt" 2>&1
"$bin" map "$out/run/map.fsmap" --layers "$out/layers" > "$out/map.txt"
grep -q "layers: 2 files" "$out/map.txt"
grep -q "section 'lidar_keyframe_scans'" "$out/map.txt"
for f in point_map.ply point_map.pcd; do cmp "$out/run/$f" "$out/layers/$f"; done
if "$bin" map "$out/run/point_map.ply" > "$out/bad.txt" 2>&1; then exit 1; fi
grep -q "point_map.ply.*not a fieldslam map" "$out/bad.txt"
echo "the map carries the point map's layers byte for byte"
