# `fieldslam vegetation` on a terrestrial scan of a pine plot (dense, centimetre spacing, floor
# removed): the terrain section of configs/terrain_forest_tls.yaml, trees with the defaults
# (docs/VEGETATION.md).
#   fieldslam vegetation --cloud ../shared/data/terrain/forest_plot/LPine1_demo.ply \
#       --config configs/vegetation_forest_tls.yaml --out /tmp/vegetation_forest
terrain:
  csf:
    class_threshold: 0.3
  grid:
    gsd_m: 0.1
    mesh_cell_m: 0.25
vegetation:
  trees:
    stem:
      gap_m: 0.05
