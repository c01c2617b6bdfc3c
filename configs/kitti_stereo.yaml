# Stereo-only visual odometry on a KITTI odometry sequence folder (image_0/, image_1/,
# calib.txt; times.txt optional), through the estimator:
#   fieldslam run --config configs/kitti_stereo.yaml --dataset SEQ_DIR --out OUT
# writes OUT/trajectory_kitti.txt, one pose per frame (cam0, first frame = identity).
estimator:
  frontends: [visual]
  keyframe_min_translation_m: 0.5
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 1.0
backend:
  window_size: 10
dataset:
  lidar: false
visual:
  opencv_threads: 1
