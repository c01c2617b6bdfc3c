# A grid key the config schema does not know (a typo of lidar.source_voxel_m).
base_config: ../../../configs/lidar_only.yaml
datasets:
  - name: forest
    simulate: ../../../configs/sim_forest.yaml
grid:
  backend.window_size: [5, 10]
  lidar.source_voxel: [0.5, 1.0]
