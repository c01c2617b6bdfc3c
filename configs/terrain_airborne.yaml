# `fieldslam terrain` on airborne LiDAR (about 1-2 points per m^2, e.g. the CSF repository's
# sample): 1 m cloth and grid, the mesh over 2 m cells (docs/TERRAIN.md).
#   fieldslam terrain --cloud ../shared/data/terrain/csf_sample.ply \
#       --config configs/terrain_airborne.yaml --out /tmp/terrain_csf
terrain:
  csf:
    cloth_resolution: 1.0
  grid:
    gsd_m: 1.0
    mesh_cell_m: 2.0
