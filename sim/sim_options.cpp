#include "sim/sim_options.hpp"

namespace fieldslam::sim {

using core::Spec;

void OriginOptions::Visit(core::ConfigVisitor& v) {
  v.Field("latitude_deg", latitude_deg,
          Spec("deg", "WGS84 latitude of the ENU origin").Range(-90, 90));
  v.Field("longitude_deg", longitude_deg,
          Spec("deg", "WGS84 longitude of the ENU origin").Range(-180, 180));
  v.Field("altitude_m", altitude_m, Spec("m", "ellipsoidal height of the ENU origin"));
}

void CanalOptions::Visit(core::ConfigVisitor& v) {
  v.Field("length_m", length_m, Spec("m", "canal length along the chainage").Range(20, 5000));
  v.Field("width_m", width_m, Spec("m", "mean water-surface width").Range(0.5, 50));
  v.Field("bank_height_m", bank_height_m,
          Spec("m", "mean height water to bank top").Range(0.2, 20));
  v.Field("width_variation", width_variation,
          Spec("", "relative amplitude of width variation along the chainage").Range(0, 0.5));
  v.Field("height_variation", height_variation,
          Spec("", "relative amplitude of bank-height variation").Range(0, 0.5));
  v.Field("variation_wavelength_m", variation_wavelength_m,
          Spec("m", "wavelength of the width/height variation").Min(1));
  v.Field("curve_amplitude_m", curve_amplitude_m,
          Spec("m", "lateral amplitude of centerline curves").Range(0, 200));
  v.Field("curve_wavelength_m", curve_wavelength_m,
          Spec("m", "wavelength of centerline curves").Min(20));
  v.Field("bank_slope_deg", bank_slope_deg, Spec("deg", "inclination of the banks").Range(10, 80));
  v.Field("water_depth_m", water_depth_m,
          Spec("m", "water depth to the canal bed").Range(0.05, 20));
  v.Field("ground_width_m", ground_width_m,
          Spec("m", "flat ground modelled beyond each bank top").Range(1, 200));
  v.Field("ground_roughness_m", ground_roughness_m,
          Spec("m", "amplitude of ground roughness").Range(0, 1));
  v.Field("bushes_per_100m", bushes_per_100m, Spec("1/100m", "bushes on the banks").Range(0, 200));
  v.Field("floating_objects_per_100m", floating_objects_per_100m,
          Spec("1/100m", "floating objects on the water").Range(0, 100));
  v.Field("dry_stretch_m", dry_stretch_m,
          Spec("m", "optional [start, end] chainage of a stretch without water"));
  v.Field("grid_resolution_m", grid_resolution_m,
          Spec("m", "heightfield cell size").Range(0.02, 1.0));
}

void ForestOptions::Visit(core::ConfigVisitor& v) {
  v.Field("size_x_m", size_x_m, Spec("m", "extent east").Range(10, 1000));
  v.Field("size_y_m", size_y_m, Spec("m", "extent north").Range(10, 1000));
  v.Field("trees_per_ha", trees_per_ha, Spec("1/ha", "tree density").Range(0, 5000));
  v.Field("dbh_min_m", dbh_min_m,
          Spec("m", "smallest trunk diameter at breast height").Range(0.02, 3));
  v.Field("dbh_max_m", dbh_max_m, Spec("m", "largest trunk diameter").Range(0.02, 3));
  v.Field("tree_height_min_m", tree_height_min_m, Spec("m", "smallest tree height").Range(1, 80));
  v.Field("tree_height_max_m", tree_height_max_m, Spec("m", "largest tree height").Range(1, 80));
  v.Field("crown_base_fraction", crown_base_fraction,
          Spec("", "crown base height over tree height").Range(0.05, 0.95));
  v.Field("crown_radius_min_m", crown_radius_min_m,
          Spec("m", "smallest crown radius").Range(0.2, 20));
  v.Field("crown_radius_max_m", crown_radius_max_m,
          Spec("m", "largest crown radius").Range(0.2, 20));
  v.Field("fuel_per_100m2", fuel_per_100m2,
          Spec("1/100m^2", "low-vegetation clumps").Range(0, 200));
  v.Field("slope_deg", slope_deg, Spec("deg", "mean terrain slope, uphill north").Range(0, 45));
  v.Field("hill_amplitude_m", hill_amplitude_m,
          Spec("m", "rolling-terrain amplitude").Range(0, 50));
  v.Field("roughness_m", roughness_m, Spec("m", "small-scale roughness amplitude").Range(0, 2));
  v.Field("corridor_half_width_m", corridor_half_width_m,
          Spec("m", "tree-free half width around the flight path").Range(0, 20));
  v.Field("grid_resolution_m", grid_resolution_m,
          Spec("m", "heightfield cell size").Range(0.02, 1));
}

void FieldOptions::Visit(core::ConfigVisitor& v) {
  v.Field("rows", rows, Spec("", "number of crop rows").Range(1, 200));
  v.Field("row_length_m", row_length_m, Spec("m", "length of each row").Range(0.5, 500));
  v.Field("row_spacing_m", row_spacing_m, Spec("m", "distance between rows").Range(0.1, 5));
  v.Field("plant_spacing_m", plant_spacing_m, Spec("m", "distance between plants").Range(0.02, 5));
  v.Field("plant_height_m", plant_height_m, Spec("m", "mean plant height").Range(0.01, 3));
  v.Field("plant_height_std_m", plant_height_std_m, Spec("m", "plant height std").Range(0, 1));
  v.Field("plant_radius_m", plant_radius_m, Spec("m", "mean canopy radius").Range(0.005, 1));
  v.Field("plant_jitter_m", plant_jitter_m, Spec("m", "plant position std").Range(0, 0.5));
  v.Field("weeds_per_m2", weeds_per_m2, Spec("1/m^2", "weed density").Range(0, 50));
  v.Field("soil_roughness_m", soil_roughness_m, Spec("m", "soil irregularity").Range(0, 0.5));
  v.Field("margin_m", margin_m, Spec("m", "bare soil around the rows").Range(0, 50));
  v.Field("grid_resolution_m", grid_resolution_m,
          Spec("m", "heightfield cell size").Range(0.005, 1));
  v.Field("scan_margin_m", scan_margin_m,
          Spec("m",
               "the gantry/lawnmower route reaches this far beyond the outer rows and the "
               "rows' ends, at most margin_m (0: from the first to the last row)")
              .Range(0, 50));
}

void FarFieldOptions::Visit(core::ConfigVisitor& v) {
  v.Field("length_m", length_m,
          Spec("m", "length of the water along x from the start").Range(20, 5000));
  v.Field("water_half_width_m", water_half_width_m,
          Spec("m", "water on either side of the route's axis (the nearest land)").Range(1, 500));
  v.Field("extent_m", extent_m,
          Spec("m", "land modelled beyond the shores and the water's ends").Range(1, 1000));
  v.Field("valley_slope_deg", valley_slope_deg,
          Spec("deg", "rise of the land away from the water").Range(0, 45));
  v.Field("hill_amplitude_m", hill_amplitude_m,
          Spec("m", "amplitude of rolling hills on the land").Range(0, 100));
  v.Field("trees_per_ha", trees_per_ha, Spec("1/ha", "tree density on the land").Range(0, 2000));
  v.Field("tree_height_min_m", tree_height_min_m, Spec("m", "smallest tree height").Range(1, 80));
  v.Field("tree_height_max_m", tree_height_max_m, Spec("m", "largest tree height").Range(1, 80));
  v.Field("crown_radius_min_m", crown_radius_min_m,
          Spec("m", "smallest crown radius").Range(0.2, 30));
  v.Field("crown_radius_max_m", crown_radius_max_m,
          Spec("m", "largest crown radius").Range(0.2, 30));
  v.Field("curve_amplitude_m", curve_amplitude_m,
          Spec("m", "lateral amplitude of the route's bends across the water").Range(0, 100));
  v.Field("curve_wavelength_m", curve_wavelength_m,
          Spec("m", "wavelength of the route's bends").Range(10, 10000));
  v.Field("grid_resolution_m", grid_resolution_m,
          Spec("m", "heightfield cell size").Range(0.1, 10));
}

void TrajectoryOptions::Visit(core::ConfigVisitor& v) {
  v.Field("type", type,
          Spec("", "path of the platform; auto picks the world's own")
              .Choices({"auto", "canal_follow", "lawnmower", "under_canopy", "gantry", "straight",
                        "static"}));
  v.Field("speed_mps", speed_mps, Spec("m/s", "cruise speed").Range(0.05, 30));
  v.Field("height_m", height_m, Spec("m", "height above water, terrain or soil").Range(0.1, 200));
  v.Field("lateral_offset_m", lateral_offset_m,
          Spec("m", "offset from the canal centerline, left positive").Range(-50, 50));
  v.Field("lane_spacing_m", lane_spacing_m,
          Spec("m", "lawnmower / gantry lane spacing").Range(0.01, 500));
  v.Field("return_to_start", return_to_start, Spec("", "come back to the start (loop closure)"));
  v.Field("overrun_m", overrun_m,
          Spec("m",
               "under_canopy: after the closed laps fly on this far along the first lap again "
               "(the overlap a survey flies past its start)")
              .Range(0, 100000));
  v.Field("knot_interval_s", knot_interval_s,
          Spec("s", "spline knot spacing; larger is smoother").Range(0.1, 20));
  v.Field("still_start_s", still_start_s,
          Spec("s",
               "the platform rests at the start this long before it moves (the still period "
               "before take-off; part of duration_s, at most a quarter of it)")
              .Range(0, 3600));
  v.Field("yaw_swing_deg", yaw_swing_deg,
          Spec("deg",
               "the heading swings off the route's by up to this and back, (1 - cos(2 pi t / "
               "period)) / 2 of it (a fast-turning platform; peak rate pi swing / period)")
              .Range(0, 720));
  v.Field("yaw_swing_period_s", yaw_swing_period_s,
          Spec("s", "period of the heading swing").Range(0.5, 3600));
}

void ImuOptions::Visit(core::ConfigVisitor& v) {
  v.Field("enabled", enabled, Spec("", "write mav0/imu0"));
  v.Field("rate_hz", rate_hz, Spec("Hz", "sample rate").Range(1, 10000));
  v.Field("gyroscope_noise_density", gyroscope_noise_density,
          Spec("rad/s/sqrt(Hz)", "gyro white noise").Min(0));
  v.Field("gyroscope_random_walk", gyroscope_random_walk,
          Spec("rad/s^2/sqrt(Hz)", "gyro bias random walk").Min(0));
  v.Field("accelerometer_noise_density", accelerometer_noise_density,
          Spec("m/s^2/sqrt(Hz)", "accel white noise").Min(0));
  v.Field("accelerometer_random_walk", accelerometer_random_walk,
          Spec("m/s^3/sqrt(Hz)", "accel bias random walk").Min(0));
  v.Field("gyroscope_initial_bias_std", gyroscope_initial_bias_std,
          Spec("rad/s", "std of the initial gyro bias").Min(0));
  v.Field("accelerometer_initial_bias_std", accelerometer_initial_bias_std,
          Spec("m/s^2", "std of the initial accel bias").Min(0));
  v.Field("misalignment_deg", misalignment_deg,
          Spec("deg", "std of the sensing-axis misalignment angles").Range(0, 10));
  v.Field("gravity_mps2", gravity_mps2, Spec("m/s^2", "gravity magnitude").Range(0, 20));
}

void GnssOptions::Visit(core::ConfigVisitor& v) {
  v.Field("enabled", enabled, Spec("", "write mav0/gnss0"));
  v.Field("rate_hz", rate_hz, Spec("Hz", "fix rate").Range(0.1, 100));
  v.Field("horizontal_sigma_m", horizontal_sigma_m,
          Spec("m", "open-sky 1-sigma horizontal error per axis").Min(0));
  v.Field("vertical_sigma_m", vertical_sigma_m,
          Spec("m", "open-sky 1-sigma vertical error").Min(0));
  v.Field("accuracy_wander", accuracy_wander,
          Spec("", "relative slow variation of the accuracy").Range(0, 0.9));
  v.Field("outlier_probability", outlier_probability,
          Spec("", "probability that a fix is an outlier").Range(0, 1));
  v.Field("outlier_magnitude_m", outlier_magnitude_m, Spec("m", "typical outlier error").Min(0));
  v.Field("dropout_rate_per_min", dropout_rate_per_min,
          Spec("1/min", "dropouts starting per minute under open sky").Min(0));
  v.Field("dropout_mean_s", dropout_mean_s, Spec("s", "mean dropout duration").Min(0));
  v.Field("canopy_sigma_factor", canopy_sigma_factor,
          Spec("", "error multiplier under full canopy").Min(1));
  v.Field("canopy_dropout_factor", canopy_dropout_factor,
          Spec("", "dropout-rate multiplier under full canopy").Min(1));
  v.Field("lever_arm_m", lever_arm_m, Spec("m", "antenna position in the body frame [x, y, z]"));
}

void LidarOptions::Visit(core::ConfigVisitor& v) {
  v.Field("enabled", enabled, Spec("", "write mav0/lidar0"));
  v.Field("rings", rings, Spec("", "number of rings (VLP-16: 16)").Range(1, 256));
  v.Field("min_elevation_deg", min_elevation_deg,
          Spec("deg", "lowest ring elevation").Range(-90, 90));
  v.Field("max_elevation_deg", max_elevation_deg,
          Spec("deg", "highest ring elevation").Range(-90, 90));
  v.Field("azimuth_step_deg", azimuth_step_deg,
          Spec("deg", "horizontal resolution").Range(0.01, 10));
  v.Field("rate_hz", rate_hz, Spec("Hz", "revolutions per second").Range(1, 50));
  v.Field("max_range_m", max_range_m, Spec("m", "maximum range").Range(1, 500));
  v.Field("min_range_m", min_range_m, Spec("m", "minimum range").Range(0, 10));
  v.Field("range_noise_m", range_noise_m, Spec("m", "1-sigma range noise").Range(0, 1));
  v.Field("water_return_fraction", water_return_fraction,
          Spec("", "return probability of steep (near-nadir) water hits").Range(0, 1));
  v.Field("water_steep_angle_deg", water_steep_angle_deg,
          Spec("deg", "largest incidence angle on water counted as steep").Range(0, 90));
  v.Field("water_oblique_return_fraction", water_oblique_return_fraction,
          Spec("", "return probability of other water hits").Range(0, 1));
  v.Field("dropout_probability", dropout_probability,
          Spec("", "random loss of any return").Range(0, 1));
  v.Field("T_body_sensor", T_body_sensor,
          Spec("m,deg", "LiDAR in the body frame [x y z roll pitch yaw]"));
}

void CameraOptions::Visit(core::ConfigVisitor& v) {
  v.Field("enabled", enabled, Spec("", "write mav0/cam0, cam1 and label0"));
  v.Field("rate_hz", rate_hz, Spec("Hz", "frame rate").Range(0.1, 100));
  v.Field("width", width, Spec("px", "image width").Range(16, 8192));
  v.Field("height", height, Spec("px", "image height").Range(16, 8192));
  v.Field("fx", fx, Spec("px", "focal length x").Min(1));
  v.Field("fy", fy, Spec("px", "focal length y").Min(1));
  v.Field("cx", cx, Spec("px", "principal point x"));
  v.Field("cy", cy, Spec("px", "principal point y"));
  v.Field("baseline_m", baseline_m, Spec("m", "stereo baseline (cam1 at +x of cam0)").Range(0, 5));
  v.Field("pixel_noise", pixel_noise, Spec("grey", "image noise std").Range(0, 50));
  v.Field("supersampling", supersampling,
          Spec("",
               "rays per pixel side averaged into each pixel (the sensor's integration over the "
               "pixel area: subpixel edges and far textures); 1 = one ray through the centre")
              .Range(1, 8));
  v.Field("write_labels", write_labels, Spec("", "write label0 class images"));
  v.Field("write_color", write_color,
          Spec("", "also write mav0/color0: RGB PNGs of cam0 (same stamps, pose and pixels)"));
  v.Field("label_noise_fraction", label_noise_fraction,
          Spec("",
               "fraction of label0 pixels replaced by a random other class id (segmentation "
               "errors; the noiseless truth is ground_truth/lidar_labels)")
              .Range(0, 1));
  v.Field("png_compression", png_compression, Spec("", "PNG compression level").Range(0, 9));
  v.Field("T_body_sensor", T_body_sensor,
          Spec("m,deg", "cam0 in the body frame [x y z roll pitch yaw]; camera z forward"));
}

void SonarOptions::Visit(core::ConfigVisitor& v) {
  v.Field("enabled", enabled, Spec("", "write mav0/sonar0"));
  v.Field("rate_hz", rate_hz, Spec("Hz", "reading rate").Range(0.1, 100));
  v.Field("cone_deg", cone_deg, Spec("deg", "full cone angle").Range(0.1, 90));
  v.Field("min_range_m", min_range_m, Spec("m", "minimum range").Range(0, 10));
  v.Field("max_range_m", max_range_m, Spec("m", "maximum range").Range(0.01, 50));
  v.Field("noise_m", noise_m, Spec("m", "range noise std").Range(0, 1));
  v.Field("T_body_sensor", T_body_sensor,
          Spec("m,deg", "sonar in the body frame [x y z roll pitch yaw]; beam along sensor x"));
}

void OutputOptions::Visit(core::ConfigVisitor& v) {
  v.Field("write_point_labels", write_point_labels,
          Spec("", "write ground_truth/lidar_labels/<ns>.label per scan"));
  v.Field("groundtruth_rate_hz", groundtruth_rate_hz,
          Spec("Hz", "rate of groundtruth.tum and state_groundtruth_estimate0").Range(1, 10000));
}

void SimOptions::Visit(core::ConfigVisitor& v) {
  v.Field("world", world,
          Spec("", "world to generate").Choices({"canal", "forest", "field", "far_field"}));
  v.Field("seed", seed, Spec("", "random seed; same seed and config give the same bytes").Min(0));
  v.Field("noise_seed", noise_seed,
          Spec("",
               "seed of the sensors' noise alone (IMU, GNSS, LiDAR, camera): the same world "
               "and flight with other noise; -1: seed")
              .Min(-1));
  v.Field("duration_s", duration_s, Spec("s", "length of the recording").Range(0.5, 7200));
  v.Field("start_time_ns", start_time_ns, Spec("ns", "stamp of the first sample").Min(0));
  v.Section("origin", origin, "WGS84 anchor of the ENU world frame");
  v.Section("canal", canal, "canal world");
  v.Section("forest", forest, "forest world");
  v.Section("field", field, "crop-field world");
  v.Section("far_field", far_field, "far-field world: water between tree-covered valley sides");
  v.Section("trajectory", trajectory, "platform path");
  v.Section("imu", imu, "IMU model");
  v.Section("gnss", gnss, "GNSS model");
  v.Section("lidar", lidar, "LiDAR model");
  v.Section("camera", camera, "stereo camera model");
  v.Section("sonar", sonar, "sonar model");
  v.Section("output", output, "extra outputs");
  v.List("faults", faults,
         Spec("",
              "sensor faults written into the data: outages, an IMU clock jump, GNSS "
              "multipath (docs/SIMULATOR.md); the ground truth stays complete"));
}

SimOptions LoadSimOptions(const std::string& path,
                          const std::vector<core::ConfigOverride>& overrides) {
  return core::LoadConfigSection<SimOptions>(path, "sim", overrides);
}

}  // namespace fieldslam::sim

#include <cmath>

#include "core/error.hpp"
#include "core/units.hpp"

namespace fieldslam::sim {

core::SE3 PoseFromXyzRpyDeg(const std::vector<double>& v, const std::string& key) {
  bool ok = v.size() == 6;
  for (double x : v) ok = ok && std::isfinite(x);
  if (!ok) {
    core::ErrorLocation loc;
    loc.key = key;
    throw core::Error(core::ErrorKind::kConfig, loc,
                      "expected [x, y, z, roll, pitch, yaw] in m and degrees (6 numbers)");
  }
  constexpr double kDeg = core::DegToRad(1.0);
  const Eigen::Quaterniond q = Eigen::AngleAxisd(v[5] * kDeg, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(v[4] * kDeg, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(v[3] * kDeg, Eigen::Vector3d::UnitX());
  return core::SE3(q.normalized(), Eigen::Vector3d(v[0], v[1], v[2]));
}

std::uint64_t NoiseSeed(const SimOptions& options) {
  return static_cast<std::uint64_t>(options.noise_seed >= 0 ? options.noise_seed : options.seed);
}

}  // namespace fieldslam::sim
