# LiDAR-inertial odometry without GNSS along an irrigation canal: configs/lidar_inertial.yaml
# (the reasons for its settings are there) with three settings for the canal's weakly
# constrained axis and yaw (docs/LIDAR_CANAL.md). On forests and fields they measured worse, so
# they are not in lidar_inertial.yaml.
#   fieldslam simulate --config configs/sim_canal_small.yaml --out SIM --set sim.camera.enabled=false
#   fieldslam run --config configs/lidar_inertial_canal.yaml --dataset SIM --out OUT
estimator:
  frontends: [imu, lidar]
  # Every scan a keyframe: a frame between keyframes is placed with the odometry's step alone,
  # and without GNSS that step along a canal is the drifting IMU prediction (jumps).
  keyframe_min_translation_m: 0.0
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
  # The still start's mean rate is the gyro bias to its standard error; with the default's wide
  # prior the final batch traded a constant yaw rate for the LiDAR's correlated yaw errors and
  # turned whole flights.
  gyro_bias_sigma_from_still_start: true
backend:
  window_size: 10
  # Levenberg-Marquardt from a large radius (a Gauss-Newton first step): at Ceres' default the
  # damping held the yaw gauge and the axis back, the solves stopped at the iteration cap and
  # the window turned as a block from solve to solve.
  initial_trust_region_radius: 1.0e12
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
    # A plane match far from its map point reads the voxel normal's small tilt, times the offset
    # along the bank, as a residual; at the map's frontier those offsets all point back, and the
    # registered steps along a canal come out short. 0.2 m keeps the matches inside surface the
    # map covers (its points are 0.18 m apart).
    max_plane_match_m: 0.2
