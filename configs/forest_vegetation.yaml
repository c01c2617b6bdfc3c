# Trees of an under-canopy forest flight (docs/VEGETATION.md): the LiDAR-inertial estimator of
# configs/forest_terrain.yaml with the vegetation mapper (returns within 20 m at 2 cm, the
# terrain layer's ground, the tree stage) writing trees.csv & co. into the run's folder.
#   fieldslam simulate --config configs/sim_forest.yaml --out SIM --set sim.duration_s=5
#   fieldslam run --config configs/forest_vegetation.yaml --dataset SIM --out RUN
# (with point_map in mapping.mappers, `fieldslam vegetation --cloud RUN` reads the whole map)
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
  mappers: [vegetation]
# Stems need centimetre points: 2 cm voxels keep a 15 cm stem's arc.
vegetation:
  keyframe_voxel_m: 0.02
  max_range_m: 20.0
terrain:
  csf:
    class_threshold: 0.2
