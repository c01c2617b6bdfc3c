# Stereo-only visual odometry where most points are far (a highway, open water, a valley seen
# from a UAV: median disparity a few pixels), at KITTI-like geometry (1241 x 376, f ~ 718 px,
# b ~ 0.54 m), through the estimator:
#   fieldslam run --config configs/stereo_far_field.yaml --dataset DATASET --out OUT
# e.g. the simulated far-field run (fieldslam simulate --config configs/sim_far_field.yaml).
# Against configs/kitti_stereo.yaml: no 60 m depth cut (points to ~2 px of disparity carry the
# rotation and, fused, the scale), the equiangular subpixel fit of the SAD costs, fusion
# covariances from the landmarks' predicted depth (unbiased at small disparity) and ORB-SLAM2's
# 2000 features per image at this size. Not for near scenes: on KITTI 06 (median disparity
# 16 px) kitti_stereo.yaml's settings measure better.
estimator:
  frontends: [visual]
  keyframe_min_translation_m: 0.5
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 1.0
backend:
  window_size: 10
dataset:
  lidar: false
  imu: false
  gnss: false
visual:
  opencv_threads: 1
  features:
    num_features: 2000
  stereo:
    max_depth_m: 1000.0
    subpixel_fit: equiangular
  map:
    fusion_covariance: prediction
