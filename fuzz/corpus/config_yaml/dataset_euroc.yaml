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
