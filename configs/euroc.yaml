# EuRoC MAV / ASL datasets: mav0/imu0 (200 Hz), mav0/cam0 + cam1 (20 Hz, 752x480), each
# sensor's sensor.yaml; ground truth in mav0/state_groundtruth_estimate0/data.csv.
#   fieldslam dataset info --dataset ../shared/data/euroc_v101_excerpt --config configs/euroc.yaml
dataset:
  format: euroc            # auto | kitti | euroc
  lidar: false             # EuRoC has no LiDAR
  stereo: true             # cam0 + cam1 pairs, paired by equal stamps
  imu: true                # imu0 samples
  decode_images: true      # false: frames carry file paths only (fast inspection)
  start_s: 0.0             # [s] skip this long after the first stamp
  duration_s: 0.0          # [s] window length, 0 = to the end
  ground_truth: ""         # "" = mav0/state_groundtruth_estimate0/data.csv when present
  euroc:
    imu: imu0              # IMU folder inside mav0
    left_camera: cam0      # left camera folder inside mav0
    right_camera: cam1     # right camera folder inside mav0
    stereo_sync_tolerance_ns: 0   # [ns] largest |t_left - t_right| of a pair

# IMU frontend (frontends/imu/imu_options.hpp; keys equal the ImuOptions field names).
# White-noise densities: EuRoC's nominal ADIS16448 values (mav0/imu0/sensor.yaml) times 10, the
# inflation advised for real platforms (Kalibr's IMU noise-model wiki): the nominal values
# describe a still sensor on a bench, while a flying MAV adds vibration and ground-truth and
# timing error (test/frontends/imu/euroc_preintegration_test.cpp checks the resulting NEES).
# The bias random walks stay nominal: the ground truth's biases drift within their 1-sigma.
imu:
  gyro_noise_density: 1.6968e-3    # [rad/s/sqrt(Hz)] 10 x sensor.yaml
  accel_noise_density: 2.0e-2      # [m/s^2/sqrt(Hz)] 10 x sensor.yaml
  gyro_random_walk: 1.9393e-5      # [rad/s^2/sqrt(Hz)] sensor.yaml
  accel_random_walk: 3.0e-3        # [m/s^3/sqrt(Hz)] sensor.yaml
  gravity_magnitude: 9.81          # [m/s^2]
  reintegration_gyro_bias_threshold: 0.01    # [rad/s]
  reintegration_accel_bias_threshold: 0.2    # [m/s^2]
  max_sample_gap_s: 0.05           # [s] EuRoC samples every 5 ms
  static_init_window_s: 1.0        # [s]
  static_init_min_samples: 100
  static_init_max_gyro_std: 0.01   # [rad/s]
  static_init_max_accel_std: 0.15  # [m/s^2]
  motion_init_min_keyframes: 4
  motion_init_gravity_tolerance: 0.1
  motion_init_estimate_gyro_bias: true
  motion_init_max_residual_rms: 0.03   # [m/s]
