#pragma once
/// The experiment `fieldslam demo` runs, embedded in the binary so the demo works from any
/// working directory without configs/: the simulator's canal (configs/sim_canal.yaml's world)
/// and the LiDAR-inertial + GNSS estimator with the point_map and water mappers
/// (configs/canal_water.yaml). The demo writes
/// it as DIR/demo.yaml and runs `fieldslam simulate` and `fieldslam run` from that file, so
///   fieldslam simulate --config DIR/demo.yaml --out D
///   fieldslam run --config DIR/demo.yaml --dataset D --out O
/// repeats it by hand.

namespace fieldslam::apps {

inline constexpr const char* kDemoConfigYaml =
    R"yaml(# fieldslam demo: the embedded default experiment (apps/demo_config.hpp). Simulate and run it
# by hand with:
#   fieldslam simulate --config demo.yaml --out DATASET
#   fieldslam run --config demo.yaml --dataset DATASET --out OUT
# The world: a UAV 2.5 m above a curved 600 m irrigation canal (configs/sim_canal.yaml), 5 s
# on the ground, then out along the canal and back at 4 m/s; 16-ring LiDAR at 10 Hz, IMU at
# 200 Hz, GNSS at 5 Hz; no camera (its rendering would take minutes).
sim:
  world: canal
  seed: 1
  duration_s: 155.0
  canal:
    length_m: 600.0
    width_m: 7.1
    bank_height_m: 3.1
    curve_amplitude_m: 20.0
    curve_wavelength_m: 300.0
    bushes_per_100m: 10.0
    floating_objects_per_100m: 2.0
  trajectory:
    type: canal_follow
    speed_mps: 4.0
    height_m: 2.5
    return_to_start: true
    still_start_s: 5.0
  lidar:
    enabled: true
    rings: 16
    rate_hz: 10.0
    T_body_sensor: [0.1, 0.0, -0.1, 0.0, 30.0, 0.0]
  camera:
    enabled: false
  gnss:
    rate_hz: 5.0
# The estimator: LiDAR-inertial odometry with GNSS (configs/lidar_inertial_gnss.yaml, with the
# canal's finer registered points); the world is aligned to ENU at the first good fix.
estimator:
  frontends: [imu, lidar, gnss]
  keyframe_min_translation_m: 0.3
  keyframe_min_rotation_deg: 5.0
  keyframe_max_interval_s: 0.5
backend:
  window_size: 10
dataset:
  stereo: false
gnss:
  lever_arm_m: [0.0, 0.0, 0.15]
lidar:
  deskew_model: constant_velocity
  # Registered points at 0.3 m voxels, as configs/lidar_inertial.yaml on the canal (docs/LIDAR.md):
  # the 16-ring scans of a canal hold heading only through fine bank detail, and a GNSS outage
  # leaves the odometry alone (docs/GNSS.md).
  source_voxel_m: 0.3
  threshold:
    min_sigma_m: 2.0
# The layers (configs/canal_water.yaml): the voxel map and the canal's water layer (surface,
# floating obstacles, width/height profile, path along the water).
mapping:
  mappers: [point_map, water]
)yaml";

}  // namespace fieldslam::apps
