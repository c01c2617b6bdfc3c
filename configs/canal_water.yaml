# The irrigation canal's layers: the LiDAR-inertial + GNSS estimator of
# configs/lidar_inertial_gnss.yaml (the reasons for its settings are there) with the point_map
# and water mappers (docs/MAPPERS.md).
#   fieldslam simulate --config configs/sim_canal.yaml --out SIM --set sim.duration_s=155 \
#       --set sim.camera.enabled=false
#   fieldslam run --config configs/canal_water.yaml --dataset SIM --out OUT
estimator:
  frontends: [imu, lidar, gnss]
  keyframe_min_translation_m: 0.3
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  stereo: false
gnss:
  lever_arm_m: [0.0, 0.0, 0.15]
lidar_frontend:
  imu_deskew: true
lidar:
  deskew_model: constant_velocity
  threshold:
    min_sigma_m: 2.0
mapping:
  mappers: [point_map, water]
