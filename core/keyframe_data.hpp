#pragma once
/// The keyframe-anchored data channel: the sensor data of a keyframe (its scan and the motion
/// the frontend deskewed it with), handed by the frontend that owns it, through the estimator,
/// to the mappers, with the keyframe's id. The scan is shared, not copied, and the per-point
/// work (deskew with the frontend's own motion, into the body frame: BodyPoints) is done on the
/// consumer's thread, so the sensor-rate path pays nothing per point. A mapper stores the points
/// in the keyframe's body frame and places them with the keyframe's newest pose from the
/// PoseBus, so it never re-reads the dataset or deskews with a model of its own.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/measurements.hpp"
#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::core {

/// One keyframe's data.
struct KeyframeData {
  std::int64_t keyframe_id = -1;  ///< Keyframe id as on the PoseBus (set by the estimator).
  Timestamp stamp_ns = 0;         ///< Keyframe stamp, ns.
  std::string source;             ///< Frontend that handed it ("lidar").
  /// The scan as recorded (LiDAR frame, per-point time), shared with the stream.
  std::shared_ptr<const LidarScan> scan;
  SE3 T_body_lidar;  ///< The LiDAR in the body frame.
  /// The frontend's deskew motion: the LiDAR pose at stamp + sweep_start_s + sweep_duration_s
  /// k / n relative to the pose at the stamp, k = 0..n (n + 1 knots, interpolated between;
  /// held at the ends); empty: the scan was not deskewed (no per-point time).
  std::vector<SE3> sweep_knots;
  double sweep_start_s = 0.0;     ///< Time of the first knot after the stamp, s.
  double sweep_duration_s = 0.0;  ///< Time spanned by the knots, s.
  /// The returns deskewed to the stamp in the body frame, m: BodyPoints(*this), filled by the
  /// consumer (MapperHost) once, or given directly (tests, embedding programs).
  std::shared_ptr<const std::vector<Eigen::Vector3f>> points_body;
  bool gravity_aligned = false;  ///< The world frame is gravity-aligned (z up): an IMU runs.
  /// The estimator's pose of the keyframe when the data was handed on (set by the estimator):
  /// the same in every run, unlike the revision a mapper thread happens to have seen.
  std::optional<SE3> T_world_body_at_handover;
};

/// The scan's returns deskewed with the sweep knots (as the frontend did) and mapped into the
/// body frame; points_body when it is set already; empty without a scan.
std::vector<Eigen::Vector3f> BodyPoints(const KeyframeData& data);

/// Where the estimator hands keyframe data. Accept is called on the estimator's thread and
/// must return at once (queue, never compute).
class KeyframeDataSink {
 public:
  virtual ~KeyframeDataSink() = default;
  /// Takes one keyframe's data.
  virtual void Accept(KeyframeData data) = 0;
};

}  // namespace fieldslam::core
