# The soil surface of a gantry scan over crop rows: the LiDAR-inertial estimator with the
# terrain mapper; 0.2 m plants need a small cloth and class threshold, the class band
# re-centred on the DEM (csf.dem_refine) and the neighbourhood vote for the plants' low flanks
# (vote; docs/TERRAIN.md).
#   fieldslam simulate --config configs/sim_field.yaml --out SIM --set sim.duration_s=20
#   fieldslam run --config configs/field_terrain.yaml --dataset SIM --out OUT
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
  mappers: [terrain]
terrain:
  keyframe_voxel_m: 0.02
  csf:
    cloth_resolution: 0.2
    class_threshold: 0.1
    dem_refine: true
  vote:
    radius_m: 0.10
    to_non_ground: 0.3
    to_ground: 0.2
    passes: 3
  grid:
    gsd_m: 0.05
    mesh_cell_m: 0.1
  traversability:
    fuzzy_cell_m: 0.1
