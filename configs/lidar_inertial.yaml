# LiDAR-inertial odometry through the estimator: IMU preintegration between keyframes (and IMU
# propagation as the registration's prediction) tightly in the window with the LiDAR's
# relative poses. Add gnss to estimator.frontends (and dataset.gnss: true) for georeferenced
# runs (configs/lidar_inertial_gnss.yaml).
#   fieldslam run --config configs/lidar_inertial.yaml --dataset SIM_DATASET --out OUT
estimator:
  frontends: [imu, lidar]
  # Every scan a keyframe: a frame between keyframes is placed with the odometry's step alone,
  # and without GNSS that step along a canal is the drifting IMU prediction (jumps).
  keyframe_min_translation_m: 0.0
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  stereo: false
  gnss: false
lidar_frontend:
  # Each return deskewed with the IMU propagation at its time once the IMU runs (the scan is
  # held until its sweep's IMU samples arrived; docs/LIDAR.md).
  imu_deskew: true
  # The registration's Hessian claims more than the scans deliver (correlated residuals):
  # divided by 3, and by 100 inside a degenerate stretch, whose solved modes' errors are
  # correlated from scan to scan (docs/LIDAR.md).
  information_inflation: 3.0
  degenerate_information_inflation: 100.0
  # Along a held (degenerate) direction the registration only hands the prediction back; a
  # tight sigma there would hold a wrong IMU velocity, so the IMU (and GNSS) decide it.
  degenerate_translation_sigma_m: 10.0
  # Each keyframe registered against the earlier keyframes of the same place (the next lap,
  # the return leg; docs/LIDAR.md): without GNSS nothing else bounds the drift. Off with GNSS
  # (configs/lidar_inertial_gnss.yaml).
  loop_closure:
    enabled: true
lidar:
  # Before the IMU initializes (and for scans it cannot deskew): constant velocity; the
  # continuous-time default estimates the sweep's motion from the LiDAR, which a canal's
  # unobservable axis makes unreliable, at several times the cost.
  deskew_model: constant_velocity
  # Registered points at 0.3 m, not the 1.2 m default tuned on KITTI's 64-ring streets: a
  # 16-ring sensor leaves a handful of points per bush or trunk at 1.2 m, which biases yaw;
  # finer points measure each bush and bank better (docs/LIDAR.md).
  source_voxel_m: 0.3
  # Behind the IMU prediction the prediction errors stay below lidar.threshold.min_motion_m and
  # the adaptive correspondence sigma falls to a few cm: the radius then rejects correct
  # matches and ICP stops short of the fit. Floored at 2 m (a fixed radius).
  threshold:
    min_sigma_m: 2.0
  # A voxel holding one ring's row of points is a line, not a plane: its "normal" follows the
  # viewpoint and pulls each scan back towards the previous one (along a canal, the steps
  # shrink). With such rows rejected, ICP can solve (and hand on) every mode above 0.001 of the
  # largest, so the bushes and bends measure the canal axis where they can (docs/LIDAR_CANAL.md).
  map:
    line_rejection_ratio: 0.05
  registration:
    remap_fraction: 0.001
