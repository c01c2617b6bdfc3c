# Stereo + IMU on an EuRoC mav0 folder (cam0/cam1 with sensor.yaml, imu0), through the
# estimator: IMU preintegration between keyframes and the visual relative poses, IMU
# propagation as the tracking prediction.
#   fieldslam run --config configs/euroc_stereo_imu.yaml --dataset MAV0_PARENT --out OUT
estimator:
  frontends: [imu, visual]
  keyframe_min_translation_m: 0.2
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  lidar: false
  gnss: false
imu:
  # EuRoC's sensor.yaml densities inflated x10 for white noise (configs/euroc.yaml).
  gyro_noise_density: 1.6968e-3
  accel_noise_density: 2.0e-2
  gyro_random_walk: 1.9393e-5
  accel_random_walk: 3.0e-3
  # A MAV standing on the ground with its rotors running vibrates (EuRoC V1_01: gyro std up to
  # 0.08 rad/s, accel std 1.1 m/s^2 while the camera does not move). The still test only has
  # to reject real motion; the 1 s means stay good.
  static_init_max_gyro_std: 0.2
  static_init_max_accel_std: 1.5
visual:
  opencv_threads: 1
