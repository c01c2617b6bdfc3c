# Stereo + IMU on a simulated dataset (fieldslam simulate: canal or forest), no GNSS:
#   fieldslam run --config configs/sim_stereo_imu.yaml --dataset SIM_DATASET --out OUT
# e.g. the under-canopy flight: fieldslam simulate --config configs/sim_forest.yaml --out F
estimator:
  frontends: [imu, visual]
  keyframe_min_translation_m: 0.5
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  lidar: false
  gnss: false
visual:
  opencv_threads: 1
