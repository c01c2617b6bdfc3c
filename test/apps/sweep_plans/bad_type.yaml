# A grid value of the wrong type (the window length is an integer).
base_config: ../../../configs/lidar_only.yaml
datasets:
  - name: forest
    simulate: ../../../configs/sim_forest.yaml
grid:
  lidar.source_voxel_m: [0.5, 1.0]
  backend.window_size: [5, ten]
