# The forest's fuel map (fire-mitigation paper): the LiDAR-inertial estimator of
# configs/lidar_inertial.yaml (the reasons for its settings are there) with the semantic mapper
# fed by the dataset's label images (mav0/label0; docs/MAPPERS.md). Colour images and the
# classical labeler instead: --set semantic.source=classical --set dataset.color=true
# --set dataset.labels=false (simulate with --set sim.camera.write_color=true).
#   fieldslam simulate --config configs/sim_forest.yaml --out SIM --set sim.duration_s=20
#   fieldslam run --config configs/forest_semantic.yaml --dataset SIM --out OUT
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
  labels: true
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
  mappers: [point_map, semantic]
semantic:
  source: labels
  fusion: bayesian
  voxel_size_m: 0.05
