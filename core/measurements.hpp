#pragma once
/// Measurement value types: what a source yields, in one time-ordered stream.
///
/// Units are SI (m, s, rad, m/s^2); stamps are int64 ns (core/time.hpp). Frames follow the
/// sensor: an ImuSample is in the IMU frame, a LidarScan's points in the LiDAR frame.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <variant>
#include <vector>

#include "core/time.hpp"

namespace fieldslam::core {

/// One IMU reading in the IMU frame.
struct ImuSample {
  Timestamp stamp_ns = 0;                           ///< Sample time, ns.
  Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< Angular rate, rad/s.
  Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< Specific force, m/s^2.
};

/// One LiDAR return in the LiDAR frame.
struct LidarPoint {
  Eigen::Vector3f position = Eigen::Vector3f::Zero();  ///< x, y, z in the LiDAR frame, m.
  float intensity = 0.0f;           ///< Intensity or reflectance, sensor units (KITTI: 0..1).
  std::int32_t time_offset_ns = 0;  ///< Time of the return relative to the scan stamp, ns.
  std::uint16_t ring = 0;           ///< Laser ring (beam) index, 0 = lowest elevation when known.
};

/// One LiDAR sweep.
struct LidarScan {
  Timestamp stamp_ns = 0;          ///< Reference time of the sweep (its start), ns.
  std::vector<LidarPoint> points;  ///< Returns in the LiDAR frame.
  bool has_point_time = false;     ///< True when time_offset_ns is measured (deskew possible).
  bool has_ring = false;           ///< True when ring is measured.
  std::string source;              ///< File or stream the scan came from (for messages).
};

/// An 8-bit single-channel image (grayscale intensities or class labels), row-major.
struct ImageU8 {
  int width = 0;                     ///< Columns, pixels.
  int height = 0;                    ///< Rows, pixels.
  std::vector<std::uint8_t> pixels;  ///< width * height values, row by row.

  bool empty() const { return width <= 0 || height <= 0 || pixels.empty(); }
  std::uint8_t at(int row, int col) const {
    return pixels[static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
                  static_cast<std::size_t>(col)];
  }
};

/// A synchronized stereo pair (left = cam0, right = cam1), as recorded (rectified or not).
struct StereoFrame {
  Timestamp stamp_ns = 0;  ///< Exposure time, ns.
  std::int64_t index = 0;  ///< Frame number in the sequence.
  ImageU8 left;            ///< Left image, grayscale.
  ImageU8 right;           ///< Right image, grayscale.
  std::string left_path;   ///< Source file of the left image (for messages).
  std::string right_path;  ///< Source file of the right image.
};

/// A GNSS receiver fix in WGS84.
struct GnssFix {
  Timestamp stamp_ns = 0;              ///< Fix time on the estimator's clock, ns.
  double latitude_deg = 0.0;           ///< WGS84 latitude, degrees.
  double longitude_deg = 0.0;          ///< WGS84 longitude, degrees.
  double altitude_m = 0.0;             ///< Height above the WGS84 ellipsoid, m.
  double horizontal_accuracy_m = 0.0;  ///< Receiver-reported 1-sigma horizontal accuracy, m.
  double vertical_accuracy_m = 0.0;    ///< Receiver-reported 1-sigma vertical accuracy, m.
  int num_satellites = 0;              ///< Satellites used, 0 when unknown.
  /// Receiver's fix quality.
  enum class Status { kNoFix, kFix, kDifferential, kRtkFloat, kRtkFixed } status = Status::kFix;
  /// True when the fix is already a position in a local metric frame (`local_position_m`, e.g.
  /// a GPS log converted by a third party) instead of latitude/longitude/altitude.
  bool local = false;
  Eigen::Vector3d local_position_m = Eigen::Vector3d::Zero();  ///< Position when `local`, m.
};

/// A pose of an external odometry (another system's trajectory used as a sensor), in that
/// odometry's own frame: consecutive poses become relative-pose measurements.
struct OdometryPose {
  Timestamp stamp_ns = 0;                                     ///< Time of the pose, ns.
  std::int64_t index = 0;                                     ///< Frame number in the source.
  Eigen::Vector3d t_odom_body = Eigen::Vector3d::Zero();      ///< Position, m.
  Eigen::Vector4d q_odom_body = Eigen::Vector4d(0, 0, 0, 1);  ///< Rotation (x, y, z, w).
};

/// Per-pixel class labels from a camera (semantic segmentation or the simulator's truth).
struct LabelImage {
  Timestamp stamp_ns = 0;  ///< Exposure time, ns.
  ImageU8 labels;          ///< One class id per pixel (see the class table of the source).
  std::string path;        ///< Source file (for messages).
};

/// A colour image from a camera (RGB, 8 bits per channel), row-major, for mappers that label
/// pixels themselves (mappers/semantic's classical labeler).
struct ColorImage {
  Timestamp stamp_ns = 0;         ///< Exposure time, ns.
  int width = 0;                  ///< Columns, pixels.
  int height = 0;                 ///< Rows, pixels.
  std::vector<std::uint8_t> rgb;  ///< width * height * 3 values: R, G, B per pixel, row by row.
  std::string path;               ///< Source file (for messages).

  bool empty() const { return width <= 0 || height <= 0 || rgb.empty(); }
};

/// One range reading of a 1D ultrasonic sensor.
struct SonarRange {
  Timestamp stamp_ns = 0;     ///< Reading time, ns.
  double range_m = 0.0;       ///< Distance to the nearest return, m.
  double min_range_m = 0.02;  ///< Sensor minimum range, m.
  double max_range_m = 4.0;   ///< Sensor maximum range, m.
  double cone_rad = 0.26;     ///< Full opening angle of the beam cone, rad.
  bool valid = true;          ///< False when the sensor reported no echo.
};

/// One element of a time-ordered measurement stream. Large payloads are shared, so copying a
/// Measurement is cheap.
using Measurement =
    std::variant<ImuSample, std::shared_ptr<const LidarScan>, std::shared_ptr<const StereoFrame>,
                 GnssFix, std::shared_ptr<const LabelImage>, SonarRange, OdometryPose,
                 std::shared_ptr<const ColorImage>>;

/// The stamp of any measurement, ns.
Timestamp StampOf(const Measurement& m);

/// Name of the measurement's type ("imu", "lidar", "stereo", "gnss", "label", "sonar", "odometry",
/// "color").
const char* KindOf(const Measurement& m);

inline Timestamp StampOf(const Measurement& m) {
  struct Visitor {
    Timestamp operator()(const ImuSample& s) const { return s.stamp_ns; }
    Timestamp operator()(const std::shared_ptr<const LidarScan>& s) const { return s->stamp_ns; }
    Timestamp operator()(const std::shared_ptr<const StereoFrame>& s) const { return s->stamp_ns; }
    Timestamp operator()(const GnssFix& s) const { return s.stamp_ns; }
    Timestamp operator()(const std::shared_ptr<const LabelImage>& s) const { return s->stamp_ns; }
    Timestamp operator()(const SonarRange& s) const { return s.stamp_ns; }
    Timestamp operator()(const OdometryPose& s) const { return s.stamp_ns; }
    Timestamp operator()(const std::shared_ptr<const ColorImage>& s) const { return s->stamp_ns; }
  };
  return std::visit(Visitor{}, m);
}

inline const char* KindOf(const Measurement& m) {
  static constexpr const char* kNames[] = {"imu",   "lidar", "stereo",   "gnss",
                                           "label", "sonar", "odometry", "color"};
  return kNames[m.index()];
}

}  // namespace fieldslam::core
