# `fieldslam terrain` on a terrestrial scan of a forest plot (dense, centimetre spacing): a 0.3 m
# cloth class threshold keeps stem bases out of the ground, the mesh over 0.25 m cells
# (docs/TERRAIN.md).
#   fieldslam terrain --cloud ../shared/data/terrain/forest_plot/LPine1_demo.ply \
#       --config configs/terrain_forest_tls.yaml --out /tmp/terrain_forest
terrain:
  csf:
    class_threshold: 0.3
  grid:
    gsd_m: 0.1
    mesh_cell_m: 0.25
