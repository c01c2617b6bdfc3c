# LiDAR-only odometry through the estimator: scan-to-map registration (frontends/lidar) as
# relative poses between keyframes, trusted only along well-constrained directions.
#   fieldslam run --config configs/lidar_only.yaml --dataset SEQ_OR_SCAN_FOLDER --out OUT
# Inputs: a KITTI sequence folder (velodyne/*.bin), a simulated dataset (mav0/lidar0), or a
# plain folder of .pcd/.ply/.bin scans with an optional times.txt.
# Not for a featureless canal or corridor: nothing observes its axis without an IMU, and the
# estimate runs away along it (docs/LIDAR_CANAL.md). Use configs/lidar_inertial.yaml there.
estimator:
  frontends: [lidar]
  keyframe_min_translation_m: 0.5
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 1.0
backend:
  window_size: 10
lidar:
  registration:
    stop_on_cycle: true
dataset:
  stereo: false
  imu: false
  gnss: false
