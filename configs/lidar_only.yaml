# LiDAR-only odometry through the estimator: scan-to-map registration (frontends/lidar) as
# relative poses between keyframes, trusted only along well-constrained directions.
#   fieldslam run --config configs/lidar_only.yaml --dataset SEQ_OR_SCAN_FOLDER --out OUT
# Inputs: a KITTI sequence folder (velodyne/*.bin), a simulated dataset (mav0/lidar0), or a
# plain folder of .pcd/.ply/.bin scans with an optional times.txt.
estimator:
  frontends: [lidar]
  keyframe_min_translation_m: 0.5
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 1.0
backend:
  window_size: 10
dataset:
  stereo: false
  imu: false
  gnss: false
