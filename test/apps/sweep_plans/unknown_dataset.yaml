# A dataset folder that is not there.
base_config: ../../../configs/lidar_only.yaml
datasets:
  - name: forest
    simulate: ../../../configs/sim_forest.yaml
  - name: missing
    path: no_such_dataset
grid:
  lidar.source_voxel_m: [0.5, 1.0]
