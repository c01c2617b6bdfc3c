# LiDAR-inertial odometry through the estimator: IMU preintegration between keyframes (and IMU
# propagation as the registration's prediction) tightly in the window with the LiDAR's
# relative poses. Add gnss to estimator.frontends (and dataset.gnss: true) for georeferenced
# runs (configs/lidar_inertial_gnss.yaml).
#   fieldslam run --config configs/lidar_inertial.yaml --dataset SIM_DATASET --out OUT
estimator:
  frontends: [imu, lidar]
  # Every scan a keyframe: frames between keyframes are placed with the LiDAR odometry alone,
  # whose lateral/roll noise (0.1 m, 0.3 m at the sim canal's turn-around) then showed as jumps;
  # as keyframes the IMU smooths them (worst step error 0.30 -> 0.14 m). No translation
  # threshold: without GNSS the odometry's along-canal step is held at the IMU's prediction,
  # whose velocity drifts (down to 0.08 m per scan for 0.405 m), so a 0.3 m threshold skipped
  # scans and placed them with that step: 0.16-0.37 m jumps (docs/LIDAR_CANAL.md, 11th session).
  keyframe_min_translation_m: 0.0
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  stereo: false
  gnss: false
lidar_backend:
  # Each return deskewed with the IMU propagation at its time once the IMU runs (the scan is
  # held until its sweep's samples arrived; docs/LIDAR.md). Sim canal + GNSS: 0.172 m APE,
  # 0.004 m worst step on the straight stretches (constant velocity alone: 0.173 m, 0.004 m;
  # continuous time alone: 0.187 m, 1.40 m worst step; IMU deskew over continuous time: 0.179 m).
  imu_deskew: true
  # The registration information is divided by 3 (information_inflation, the default), by 100
  # inside a degenerate stretch (degenerate_information_inflation, the default; docs/LIDAR.md):
  # sim forest 0.069 -> 0.044 m APE at 3 instead of 100; the canal, degenerate throughout,
  # keeps 100.
  information_inflation: 3.0
  degenerate_information_inflation: 100.0
  # Along a held (degenerate) direction the registration only hands the prediction back; at
  # 1 m per scan that kept a wrong IMU velocity (sim canal started in motion, with GNSS: 5.92 ->
  # 1.96 m APE at 10 m; without GNSS, seeds 1 / 2 / 3: 14.9 / 16.3 / 9.1 m at 1 m, 2.96 / 2.46 /
  # 14.1 m at 10 m, within the canal's spread; docs/LIDAR_CANAL.md, "The simulator's ray hits").
  # The figures in the comments here predate that section's simulator fix.
  degenerate_translation_sigma_m: 10.0
  # Each keyframe registered against the earlier keyframes of the same place (the next lap,
  # the return leg; docs/LIDAR.md). Without GNSS, final batch (the inflation 100 for every scan
  # then): sim forest 100 s 0.114 -> 0.080 m APE; sim canal 4.07 -> 1.17 m (seed 3: 22.2 ->
  # 8.05 m), under backend.loop_loss (Cauchy, 3 sigma; without it 0.090 m and 4.70 m) and with
  # one more search after the final batch
  # (loop_closure.batch_passes; without it 0.080 m, 2.91 m). Online it keeps the estimate
  # consistent with the earlier pass, not more accurate. About 0.1 s per attempt, one a second,
  # as a background task (loop_closure.background). (Off with GNSS:
  # configs/lidar_inertial_gnss.yaml.)
  loop_closure:
    enabled: true
lidar:
  # Before the IMU initializes (and for scans it cannot deskew): constant velocity, not the
  # continuous-time default, which measured worse on the canal (above) at about 5x the cost.
  deskew_model: constant_velocity
  # Registered points at 0.3 m, not the 1.2 m default tuned on KITTI's 64-ring streets: a
  # 16-ring sensor leaves a handful of points per bush or trunk at 1.2 m, which biased yaw
  # (sim forest 100 s, no GNSS: 3.33 -> 0.53 m APE at 0.6 m). From 0.6 to 0.3 m the
  # odometry's per-scan lateral error fell by 27-52 % and its yaw error by 11-38 % on the canal
  # (seeds 1 / 5 / 6), and over the 150 s canal flights of seeds 1-16 without GNSS the APE
  # went from 1.02 m mean (0.60 m median, 4.35 m worst) to 0.49 m (0.30 m, 1.39 m) and the
  # KITTI drift from 0.66 % (0.49 %) to 0.37 % (0.28 %): 10 of the 16 flights within 0.3 %
  # instead of 2 (0.4 m: 0.64 %, 0.5 m: 2.30 % mean with one flight at 41.7 m;
  # docs/LIDAR_CANAL.md, 14th session). On seeds 17-24, simulated after that choice: 0.61 ->
  # 0.56 % mean drift (1 -> 2 of 8 within 0.3 %). Sim forest: 0.036 -> 0.022 m APE. The
  # registration takes about a fifth longer; the window and the final batch solve faster
  # (bench/BENCHMARK.md).
  source_voxel_m: 0.3
  # With the IMU prediction the prediction errors stay below lidar.threshold.min_motion_m and
  # the adaptive correspondence sigma falls to a few cm: the radius then rejects correct
  # matches to the map's sparser points and ICP stops short of the fit (under-corrected steps
  # that add up). Floored at 2 m (a fixed radius). Sim forest 100 s, no GNSS: 0.225 -> 0.090 m
  # APE (without loop closure 0.529 -> 0.114 m); sim canal no GNSS 3.63 -> 1.08 m with the closures
  # on the scan's thread (4.70 m in the background: the canal swings by metres; docs/LIDAR.md).
  threshold:
    min_sigma_m: 2.0
  # A voxel holding one ring's row of points is a line, not a plane (lidar.map.
  # line_rejection_ratio): its "normal" follows the viewpoint it was seen from and pulls each
  # scan back towards the previous one, which on the canal shortened the along-canal steps by
  # half against the odometry's own map. With lines rejected, ICP holds (and the frontend
  # floors) only the 6x6 modes below 0.001 of the largest (was 0.005, 0.02 before): the bushes
  # then measure the canal axis on most scans. No GNSS, 150 s, seeds 1-8, at 0.6 m source
  # voxels: 0.55 / 0.48 / 1.73 / 4.35 / 0.49 / 1.20 / 1.43 / 1.56 m APE against 2.65 / 6.54 /
  # 3.59 / 4.01 / 8.76 / 3.23 / 0.92 / 3.44 m at 0.005 without the test (docs/LIDAR_CANAL.md,
  # 13th session; seeds 1-3 re-measured in the 14th on flights simulated after the ray fix).
  # At 0.3 m source voxels without the test every flight runs away (seeds 1-8: 26-69 m).
  map:
    line_rejection_ratio: 0.05
  registration:
    remap_fraction: 0.001
