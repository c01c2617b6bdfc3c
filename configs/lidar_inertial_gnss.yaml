# LiDAR-inertial odometry with GNSS: the world is aligned to ENU at the first good fix
# (yaw-only, gravity comes from the IMU); the simulator's antenna lever arm.
#   fieldslam run --config configs/lidar_inertial_gnss.yaml --dataset SIM_DATASET --out OUT
estimator:
  frontends: [imu, lidar, gnss]
  # Every scan (0.4 m apart at 4 m/s) a keyframe: a frame between keyframes is placed with the
  # LiDAR odometry alone, whose lateral/roll noise would show as jumps; the IMU smooths keyframes.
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
  # Each return deskewed with the IMU propagation at its time once the IMU runs (the scan is
  # held until its sweep's IMU samples arrived; docs/LIDAR.md).
  imu_deskew: true
  # Loop closure (on in configs/lidar_inertial.yaml) stays off: the fixes bound the drift, and
  # closures gave mixed results here (docs/LIDAR.md).
lidar:
  # Before the IMU initializes (and for scans it cannot deskew): constant velocity; the
  # continuous-time default estimates the sweep's motion from the LiDAR, which a canal's
  # unobservable axis makes unreliable, at several times the cost.
  deskew_model: constant_velocity
  # Source voxels stay at the 1.2 m default: with GNSS, finer points gained little, and a
  # flight started in motion (velocity unknown) did worse with them (docs/LIDAR.md).
  # Behind the IMU prediction the adaptive correspondence sigma falls to a few cm, the radius
  # rejects correct matches and ICP stops short of the fit. Floored at 2 m (a fixed radius).
  threshold:
    min_sigma_m: 2.0
