# LiDAR-inertial odometry with GNSS: the world is aligned to ENU at the first good fix
# (yaw-only, gravity comes from the IMU); the simulator's antenna lever arm.
#   fieldslam run --config configs/lidar_inertial_gnss.yaml --dataset SIM_DATASET --out OUT
estimator:
  frontends: [imu, lidar, gnss]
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
gnss:
  lever_arm_m: [0.0, 0.0, 0.15]
lidar_backend:
  # Each return deskewed with the IMU propagation at its time once the IMU runs (the scan is
  # held until its sweep's samples arrived; docs/LIDAR.md). Sim canal + GNSS: 0.172 m APE,
  # 0.004 m worst step on the straight stretches (constant velocity alone: 0.173 m, 0.004 m;
  # continuous time alone: 0.187 m, 1.40 m worst step; IMU deskew over continuous time: 0.179 m).
  imu_deskew: true
  # Loop closure (on in configs/lidar_inertial.yaml) is off with GNSS: the fixes bound the
  # drift and the closures measured mixed here (sim canal test flight APE 0.083 -> 0.073 m,
  # drift 0.27 -> 0.18 %; the demo's flight APE 0.083 -> 0.078 m but drift 0.24 -> 0.34 % and
  # RPE over 10 m 0.047 -> 0.067 m; online 0.178 -> 0.193 m).
lidar:
  # Before the IMU initializes (and for scans it cannot deskew): constant velocity, not the
  # continuous-time default, which measured worse on the canal (above) at about 5x the cost.
  deskew_model: constant_velocity
  # configs/lidar_inertial.yaml registers at 0.6 m source voxels; with GNSS the 1.2 m default
  # stays: 0.6 m gained little here (sim canal 0.087 -> 0.083 m APE) and a flight started in
  # motion (velocity unknown at the start) measured 5.9 m APE at 0.6 m against 1.5 m at 1.2 m.
  # With the IMU prediction the prediction errors stay below lidar.threshold.min_motion_m and
  # the adaptive correspondence sigma falls to a few cm: the radius then rejects correct
  # matches to the map's sparser points and ICP stops short of the fit (under-corrected steps
  # that add up). Floored at 2 m (a fixed radius). Sim canal + GNSS: 0.083 -> 0.085 m APE;
  # started in motion 1.51 -> 1.10 m; no-GNSS and forest figures in configs/lidar_inertial.yaml.
  threshold:
    min_sigma_m: 2.0
