# LiDAR-inertial odometry through the estimator: IMU preintegration between keyframes (and IMU
# propagation as the registration's prediction) tightly in the window with the LiDAR's
# relative poses. Add gnss to estimator.frontends (and dataset.gnss: true) for georeferenced
# runs (configs/lidar_inertial_gnss.yaml).
#   fieldslam run --config configs/lidar_inertial.yaml --dataset SIM_DATASET --out OUT
estimator:
  frontends: [imu, lidar]
  # Every scan (0.4 m apart at 4 m/s) a keyframe: frames between keyframes are placed with the
  # LiDAR odometry alone, whose lateral/roll noise (0.1 m, 0.3 m at the sim canal's turn-around)
  # then showed as jumps; as keyframes the IMU smooths them (worst step error 0.30 -> 0.14 m).
  keyframe_min_translation_m: 0.3
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  stereo: false
  gnss: false
lidar:
  # Constant-velocity deskew here, not the continuous-time default: on the simulated canal with
  # GNSS it measured 0.172 m APE and a worst frame-to-frame step of 0.135 m, against 0.181 m
  # and a 0.909 m jump with continuous time (docs/LIDAR.md), at about a fifth of the cost. The
  # IMU-propagated per-point deskew (LidarOdometry's MotionPrediction) is not wired yet.
  deskew_model: constant_velocity
