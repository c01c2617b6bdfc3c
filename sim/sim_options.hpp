#pragma once
/// Configuration of `fieldslam simulate`: the `sim` section of configs/sim_*.yaml.
///
/// Units are in the names (m, s, deg, Hz). Extrinsics are `[x, y, z, roll, pitch, yaw]` in m
/// and degrees, rotation R = Rz(yaw) Ry(pitch) Rx(roll), mapping sensor points into the body
/// frame (T_body_sensor). The body frame is the IMU frame (x forward, y left, z up).

#include <cstdint>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "sim/faults.hpp"

namespace fieldslam::sim {

/// WGS84 anchor of the world's ENU frame.
struct OriginOptions {
  double latitude_deg = 38.5715;   ///< Latitude of the ENU origin, deg.
  double longitude_deg = -7.9135;  ///< Longitude of the ENU origin, deg.
  double altitude_m = 180.0;       ///< Ellipsoidal height of the ENU origin, m.
  void Visit(core::ConfigVisitor& v);
};

/// The canal world: a trapezoidal irrigation canal along a curved centerline.
struct CanalOptions {
  double length_m = 600.0;                 ///< Canal length along the chainage, m.
  double width_m = 7.1;                    ///< Mean water-surface width, m.
  double bank_height_m = 3.1;              ///< Mean height from water to bank top, m.
  double width_variation = 0.08;           ///< Relative amplitude of the width variation.
  double height_variation = 0.08;          ///< Relative amplitude of the bank-height variation.
  double variation_wavelength_m = 90.0;    ///< Wavelength of width/height variation, m.
  double curve_amplitude_m = 20.0;         ///< Lateral amplitude of the centerline curves, m.
  double curve_wavelength_m = 300.0;       ///< Wavelength of the centerline curves, m.
  double bank_slope_deg = 40.0;            ///< Inclination of the banks, deg.
  double water_depth_m = 1.0;              ///< Depth from water surface to canal bed, m.
  double ground_width_m = 20.0;            ///< Flat ground modelled beyond each bank top, m.
  double ground_roughness_m = 0.05;        ///< Amplitude of ground roughness, m.
  double bushes_per_100m = 10.0;           ///< Bushes on the banks per 100 m of canal.
  double floating_objects_per_100m = 2.0;  ///< Floating objects per 100 m of water.
  std::vector<double> dry_stretch_m;       ///< Optional [start, end] chainage without water, m.
  double grid_resolution_m = 0.1;          ///< Heightfield cell size, m.
  void Visit(core::ConfigVisitor& v);
};

/// The forest world: trees, low fuel vegetation, sloped rough terrain.
struct ForestOptions {
  double size_x_m = 80.0;              ///< Extent east, m.
  double size_y_m = 80.0;              ///< Extent north, m.
  double trees_per_ha = 350.0;         ///< Tree density, trees per hectare.
  double dbh_min_m = 0.15;             ///< Smallest trunk diameter at breast height, m.
  double dbh_max_m = 0.50;             ///< Largest trunk diameter, m.
  double tree_height_min_m = 8.0;      ///< Smallest tree height, m.
  double tree_height_max_m = 18.0;     ///< Largest tree height, m.
  double crown_base_fraction = 0.45;   ///< Crown base height over tree height.
  double crown_radius_min_m = 1.5;     ///< Smallest crown radius, m.
  double crown_radius_max_m = 3.0;     ///< Largest crown radius, m.
  double fuel_per_100m2 = 6.0;         ///< Low-vegetation (fuel) clumps per 100 m^2.
  double slope_deg = 8.0;              ///< Mean terrain slope (uphill towards north), deg.
  double hill_amplitude_m = 1.5;       ///< Amplitude of rolling terrain, m.
  double roughness_m = 0.08;           ///< Small-scale roughness amplitude, m.
  double corridor_half_width_m = 2.0;  ///< Tree-free half width around the flight path, m.
  double grid_resolution_m = 0.1;      ///< Heightfield cell size, m.
  void Visit(core::ConfigVisitor& v);
};

/// The field world: crop rows and weeds on nearly planar soil.
struct FieldOptions {
  int rows = 8;                      ///< Number of crop rows.
  double row_length_m = 20.0;        ///< Length of each row, m.
  double row_spacing_m = 0.75;       ///< Distance between rows, m.
  double plant_spacing_m = 0.14;     ///< Distance between plants in a row, m.
  double plant_height_m = 0.20;      ///< Mean plant height, m.
  double plant_height_std_m = 0.03;  ///< Standard deviation of plant height, m.
  double plant_radius_m = 0.06;      ///< Mean plant canopy radius, m.
  double plant_jitter_m = 0.015;     ///< Standard deviation of plant position along/across, m.
  double weeds_per_m2 = 0.4;         ///< Weed density, per m^2.
  double soil_roughness_m = 0.01;    ///< Soil irregularity amplitude, m.
  double margin_m = 3.0;             ///< Bare soil around the rows, m.
  double grid_resolution_m = 0.02;   ///< Heightfield cell size, m.
  /// The gantry / lawnmower route reaches this far beyond the first and last row and the rows'
  /// ends, m, at most margin_m (0: lanes from the first to the last row, along the rows' length).
  double scan_margin_m = 0.0;
  void Visit(core::ConfigVisitor& v);
};

/// The far-field world: a straight stretch of water between tree-covered valley sides, so that
/// most of what a camera moving along it sees lies 20-150 m away (sim/far_field_world.cpp).
struct FarFieldOptions {
  double length_m = 400.0;            ///< Length of the water along x (east) from the start, m.
  double water_half_width_m = 20.0;   ///< Water on either side of the route's axis, m.
  double extent_m = 150.0;            ///< Land modelled beyond the shores and the water's ends, m.
  double valley_slope_deg = 6.0;      ///< Rise of the land away from the water, deg.
  double hill_amplitude_m = 4.0;      ///< Amplitude of rolling hills on the land, m.
  double trees_per_ha = 40.0;         ///< Tree density on the land, trees per hectare.
  double tree_height_min_m = 8.0;     ///< Smallest tree height, m.
  double tree_height_max_m = 22.0;    ///< Largest tree height, m.
  double crown_radius_min_m = 2.0;    ///< Smallest crown radius, m.
  double crown_radius_max_m = 5.0;    ///< Largest crown radius, m.
  double curve_amplitude_m = 3.0;     ///< Lateral amplitude of the route's bends, m.
  double curve_wavelength_m = 200.0;  ///< Wavelength of the route's bends, m.
  double grid_resolution_m = 1.0;     ///< Heightfield cell size, m.
  void Visit(core::ConfigVisitor& v);
};

/// The platform's path.
struct TrajectoryOptions {
  std::string type = "auto";        ///< canal_follow, lawnmower, under_canopy, gantry, static.
  double speed_mps = 4.0;           ///< Cruise speed, m/s.
  double height_m = 2.5;            ///< Height above water / terrain / soil, m.
  double lateral_offset_m = 0.0;    ///< Offset from the canal centerline (left +), m.
  double lane_spacing_m = 10.0;     ///< Lawnmower / gantry lane spacing, m.
  bool return_to_start = true;      ///< Come back to the start (loop closure).
  double overrun_m = 0.0;           ///< under_canopy: fly on past the start this far, m.
  double knot_interval_s = 1.0;     ///< Spline knot spacing (larger = smoother), s.
  double still_start_s = 2.0;       ///< Rest before moving (in duration_s, <= 1/4 of it), s.
  double yaw_swing_deg = 0.0;       ///< Heading swing off the route's heading (0: none), deg.
  double yaw_swing_period_s = 4.0;  ///< Period of the heading swing, s.
  void Visit(core::ConfigVisitor& v);
};

/// IMU noise model (Kalibr/EuRoC continuous-time densities).
struct ImuOptions {
  bool enabled = true;                           ///< Write imu0.
  double rate_hz = 200.0;                        ///< Sample rate, Hz.
  double gyroscope_noise_density = 1.7e-4;       ///< rad/s/sqrt(Hz).
  double gyroscope_random_walk = 2.0e-5;         ///< rad/s^2/sqrt(Hz).
  double accelerometer_noise_density = 2.0e-3;   ///< m/s^2/sqrt(Hz).
  double accelerometer_random_walk = 3.0e-3;     ///< m/s^3/sqrt(Hz).
  double gyroscope_initial_bias_std = 2.0e-3;    ///< rad/s.
  double accelerometer_initial_bias_std = 0.03;  ///< m/s^2.
  double misalignment_deg = 0.0;                 ///< Std of axis misalignment angles, deg.
  double gravity_mps2 = 9.81;                    ///< Gravity magnitude, m/s^2.
  void Visit(core::ConfigVisitor& v);
};

/// GNSS receiver model.
struct GnssOptions {
  bool enabled = true;                 ///< Write gnss0.
  double rate_hz = 5.0;                ///< Fix rate, Hz.
  double horizontal_sigma_m = 0.3;     ///< Open-sky 1-sigma horizontal error, m.
  double vertical_sigma_m = 0.6;       ///< Open-sky 1-sigma vertical error, m.
  double accuracy_wander = 0.2;        ///< Relative slow variation of the accuracy.
  double outlier_probability = 0.005;  ///< Probability a fix is an outlier.
  double outlier_magnitude_m = 8.0;    ///< Typical outlier error, m.
  double dropout_rate_per_min = 0.5;   ///< Dropouts starting per minute (open sky).
  double dropout_mean_s = 2.0;         ///< Mean dropout duration, s.
  double canopy_sigma_factor = 4.0;    ///< Error multiplier under full canopy.
  double canopy_dropout_factor = 6.0;  ///< Dropout-rate multiplier under full canopy.
  std::vector<double> lever_arm_m = {0.0, 0.0, 0.15};  ///< Antenna in the body frame, m.
  void Visit(core::ConfigVisitor& v);
};

/// Spinning multi-ring LiDAR.
struct LidarOptions {
  bool enabled = true;                         ///< Write lidar0.
  int rings = 16;                              ///< Number of rings (16, 32, 64, 128).
  double min_elevation_deg = -15.0;            ///< Lowest ring elevation, deg.
  double max_elevation_deg = 15.0;             ///< Highest ring elevation, deg.
  double azimuth_step_deg = 0.2;               ///< Horizontal resolution, deg.
  double rate_hz = 10.0;                       ///< Revolutions per second, Hz.
  double max_range_m = 100.0;                  ///< Maximum range, m.
  double min_range_m = 0.5;                    ///< Minimum range, m.
  double range_noise_m = 0.03;                 ///< 1-sigma range noise, m.
  double water_return_fraction = 0.3;          ///< Return probability of steep water hits.
  double water_steep_angle_deg = 15.0;         ///< Max incidence angle counted as steep, deg.
  double water_oblique_return_fraction = 0.0;  ///< Return probability of other water hits.
  double dropout_probability = 0.0;            ///< Random loss of any return.
  std::vector<double> T_body_sensor = {0.1, 0.0, -0.1, 0.0, 30.0, 0.0};  ///< x y z r p y.
  void Visit(core::ConfigVisitor& v);
};

/// Stereo camera with class-label images (and optionally colour images of cam0).
struct CameraOptions {
  bool enabled = true;       ///< Write cam0, cam1, label0.
  double rate_hz = 10.0;     ///< Frame rate, Hz.
  int width = 752;           ///< Image width, px.
  int height = 480;          ///< Image height, px.
  double fx = 460.0;         ///< Focal length x, px.
  double fy = 460.0;         ///< Focal length y, px.
  double cx = 376.0;         ///< Principal point x, px.
  double cy = 240.0;         ///< Principal point y, px.
  double baseline_m = 0.25;  ///< Stereo baseline, m.
  double pixel_noise = 2.0;  ///< Image noise std, grey levels.
  /// Rays per pixel side averaged into each pixel (a box filter over the pixel's area, as a
  /// sensor integrates light; needed where surfaces are far and edges subpixel). 1: one ray
  /// through the pixel centre.
  int supersampling = 1;
  bool write_labels = true;  ///< Write label0 images.
  bool write_color = false;  ///< Also write color0: RGB images of cam0 (same pose and pixels).
  /// Fraction 0..1 of label0 pixels replaced by a random other class (segmentation errors).
  double label_noise_fraction = 0.0;
  int png_compression = 1;  ///< PNG compression level 0..9.
  /// cam0 in the body frame (x y z roll pitch yaw; camera z forward, x right, y down).
  std::vector<double> T_body_sensor = {0.15, 0.125, -0.05, -110.0, 0.0, -90.0};
  void Visit(core::ConfigVisitor& v);
};

/// Ultrasonic range sensor (HC-SR04-like) pointing down from the gantry.
struct SonarOptions {
  bool enabled = false;       ///< Write sonar0 (defaults on in the field config).
  double rate_hz = 10.0;      ///< Reading rate, Hz.
  double cone_deg = 15.0;     ///< Full cone angle, deg.
  double min_range_m = 0.02;  ///< Minimum range, m.
  double max_range_m = 4.0;   ///< Maximum range, m.
  double noise_m = 0.003;     ///< Range noise std, m.
  std::vector<double> T_body_sensor = {0.0, 0.0, -0.05, 0.0, 90.0, 0.0};  ///< Looks down.
  void Visit(core::ConfigVisitor& v);
};

/// What is written besides the sensor data.
struct OutputOptions {
  bool write_point_labels = true;      ///< Per-point class files of every LiDAR scan.
  double groundtruth_rate_hz = 200.0;  ///< Rate of the ground-truth trajectory, Hz.
  void Visit(core::ConfigVisitor& v);
};

struct SimOptions;
/// The seed of the sensors' noise streams (SimOptions::noise_seed, else seed).
std::uint64_t NoiseSeed(const SimOptions& options);

/// The whole `sim` section.
struct SimOptions {
  std::string world = "canal";  ///< canal, forest or field.
  long long seed = 1;           ///< Random seed: same seed and config, same bytes.
  /// Seed of the sensors' noise alone (IMU, GNSS, LiDAR, camera); -1: `seed`. The same world
  /// and flight recorded again with other noise (a map's replay).
  long long noise_seed = -1;
  double duration_s = 60.0;                               ///< Length of the recording, s.
  long long start_time_ns = 1'700'000'000'000'000'000LL;  ///< Stamp of t = 0, ns.
  OriginOptions origin;
  CanalOptions canal;
  ForestOptions forest;
  FieldOptions field;
  FarFieldOptions far_field;
  TrajectoryOptions trajectory;
  ImuOptions imu;
  GnssOptions gnss;
  LidarOptions lidar;
  CameraOptions camera;
  SonarOptions sonar;
  OutputOptions output;
  std::vector<FaultOptions> faults;  ///< Outages, clock jumps, multipath (sim/faults.hpp).
  void Visit(core::ConfigVisitor& v);
};

/// Wraps SimOptions as the top-level `sim:` section (for writing DIR/config.yaml).
struct SimConfigFile {
  SimOptions sim;
  void Visit(core::ConfigVisitor& v) {
    v.Section("sim", sim, "the simulator (fieldslam simulate)");
  }
};

/// Loads the `sim` section of a YAML file with `--set sim.x=y` overrides.
SimOptions LoadSimOptions(const std::string& path,
                          const std::vector<core::ConfigOverride>& overrides = {});

}  // namespace fieldslam::sim

#include "core/se3.hpp"

namespace fieldslam::sim {

/// T_body_sensor from [x, y, z, roll, pitch, yaw] (m, deg), R = Rz(yaw) Ry(pitch) Rx(roll).
/// Throws kConfig naming `key` unless there are exactly 6 finite numbers.
core::SE3 PoseFromXyzRpyDeg(const std::vector<double>& v, const std::string& key);

}  // namespace fieldslam::sim
