# fieldslam sweep: LiDAR odometry's source voxel against the window length, over two short
# simulated forest flights and the first KITTI 00 scans (docs/EXPERIMENTS.md).
#   fieldslam sweep --plan configs/sweeps/lidar_voxel_window.yaml --out out/sweep
# Paths are relative to this file's folder.
base_config: ../lidar_only.yaml
datasets:
  - name: kitti00
    path: ../../../shared/data/kitti_scans
    ground_truth: ../../../shared/data/kitti_gt/poses/00.txt
  - name: forest_sparse
    simulate: ../sim_forest.yaml
    simulate_set: [sim.duration_s=4, sim.camera.enabled=false, sim.forest.trees_per_ha=200]
  - name: forest_dense
    simulate: ../sim_forest.yaml
    simulate_set: [sim.duration_s=4, sim.camera.enabled=false, sim.forest.trees_per_ha=600]
grid:
  lidar.source_voxel_m: [0.5, 1.0]
  backend.window_size: [5, 10]
threads: 1
