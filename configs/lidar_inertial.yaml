# LiDAR-inertial odometry through the estimator: IMU preintegration between keyframes (and IMU
# propagation as the registration's prediction) tightly in the window with the LiDAR's
# relative poses. Add gnss to estimator.frontends (and dataset.gnss: true) for georeferenced
# runs (configs/lidar_inertial_gnss.yaml).
#   fieldslam run --config configs/lidar_inertial.yaml --dataset SIM_DATASET --out OUT
estimator:
  frontends: [imu, lidar]
  keyframe_min_translation_m: 0.5
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  stereo: false
  gnss: false
