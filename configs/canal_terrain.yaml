# The dry ground of a UAV flight along an irrigation canal (banks, bank tops, the dry stretch's
# bed): the LiDAR-inertial estimator with the terrain mapper (docs/TERRAIN.md). The water
# surface is the lowest return over the wet stretches, so the cloth rests on it there; the DEM
# is scored on the dry ground only.
#   fieldslam simulate --config configs/sim_canal_small.yaml --out SIM --set sim.duration_s=20
#   fieldslam run --config configs/canal_terrain.yaml --dataset SIM --out OUT
# (estimator settings: those of configs/lidar_inertial.yaml, where their reasons are)
estimator:
  frontends: [imu, lidar]
  keyframe_min_translation_m: 0.0
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
  # The estimator settings of configs/lidar_inertial_canal.yaml (the reasons are there).
  gyro_bias_sigma_from_still_start: true
backend:
  window_size: 10
  initial_trust_region_radius: 1.0e12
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
    max_plane_match_m: 0.2
mapping:
  mappers: [terrain]
terrain:
  keyframe_voxel_m: 0.1
  max_range_m: 15.0
  csf:
    rigidness: 1
    cloth_resolution: 0.25
    class_threshold: 0.2
