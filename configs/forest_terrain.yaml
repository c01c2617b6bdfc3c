# The terrain layer of an under-canopy forest flight: the LiDAR-inertial estimator of
# configs/lidar_inertial.yaml with the terrain mapper (docs/TERRAIN.md).
#   fieldslam simulate --config configs/sim_forest.yaml --out SIM --set sim.duration_s=20
#   fieldslam run --config configs/forest_terrain.yaml --dataset SIM --out OUT
# (estimator settings: those of configs/lidar_inertial.yaml, where their reasons are)
estimator:
  frontends: [imu, lidar]
  keyframe_min_translation_m: 0.0
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  stereo: false
  gnss: false
lidar_frontend:
  imu_deskew: true
  information_inflation: 3.0
  degenerate_information_inflation: 100.0
  degenerate_translation_sigma_m: 10.0
  loop_closure:
    enabled: true
lidar:
  deskew_model: constant_velocity
  source_voxel_m: 0.3
  threshold:
    min_sigma_m: 2.0
  map:
    line_rejection_ratio: 0.05
  registration:
    remap_fraction: 0.001
mapping:
  mappers: [point_map, terrain]
terrain:
  keyframe_voxel_m: 0.1
  max_range_m: 15.0
  csf:
    class_threshold: 0.2
