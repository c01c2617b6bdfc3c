# LiDAR-inertial odometry with GNSS: the world is aligned to ENU at the first good fix
# (yaw-only, gravity comes from the IMU); the simulator's antenna lever arm.
#   fieldslam run --config configs/lidar_inertial_gnss.yaml --dataset SIM_DATASET --out OUT
estimator:
  frontends: [imu, lidar, gnss]
  keyframe_min_translation_m: 0.5
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  stereo: false
gnss:
  lever_arm_m: [0.0, 0.0, 0.15]
