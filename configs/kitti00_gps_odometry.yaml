# KITTI 00: a recorded odometry (evo's KITTI_00_ORB.txt, as relative poses) fused with the
# real GPS of the drive (../shared/data/kitti00_gps: local metric frame, its own clock).
# The world is the odometry's first camera frame (y down), so the GPS alignment is full 3-D;
# the receiver clock is searched within +-1 s of the configured offset and then estimated.
# fieldslam run --config configs/kitti00_gps_odometry.yaml --dataset ../shared/data/kitti00_gps
# (paths below are taken from the dataset folder).
dataset:
  format: odometry
  ground_truth: ../kitti_gt/poses/00.txt
  odometry:
    trajectory: ../evo_test/KITTI_00_ORB.txt
    times: ../evo_test/KITTI_00_gt_times.txt
    gnss: KittiGps_converted.txt
    gnss_clock: first_pose
estimator:
  frontends: [odometry, gnss]
  keyframe_min_translation_m: 0.5
  keyframe_max_interval_s: 1.0
backend:
  window_size: 10
  final_batch: true
  # The weights of the odometry and the GPS from the batch's residuals (variance component
  # estimation, backends/variance_components.hpp) instead of the sigmas below alone.
  variance_components: true
# ORB-SLAM2 stereo on KITTI: about 1-2 % translation and 0.003 deg/m rotation error.
odometry:
  translation_sigma_fraction: 0.02
  translation_sigma_min_m: 0.01
  rotation_sigma_deg_per_m: 0.003
  rotation_sigma_min_deg: 0.05
gnss:
  default_horizontal_sigma_m: 0.5
  default_vertical_sigma_m: 0.5
  alignment: full
  alignment_min_travel_m: 30.0
  time_offset_s: 0.0
  time_offset_search_s: 1.0
  estimate_time_offset: true
  # The OXTS GPS/IMU in the cam0 frame (x right, y down, z forward), from KITTI's raw
  # calibration of the drive (calib_imu_to_velo, calib_velo_to_cam): 0.32 m left, 0.72 m below
  # and 1.08 m behind the left camera.
  lever_arm_m: [-0.32, 0.72, -1.08]
