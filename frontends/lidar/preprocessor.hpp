#pragma once
/// Preprocess: a LidarScan -> clean points in the LiDAR frame at the scan stamp.
///
/// Drops non-finite returns and returns outside [min_range_m, max_range_m], and deskews with
/// per-point time: a return measured at t = time_offset_ns (s after the scan stamp) is mapped
/// to the frame at the stamp by p_0 = Exp(xi * t) p_t, with xi = (v, w) the sensor's body
/// twist (m/s, rad/s, LiDAR frame, core::SE3 tangent order), i.e. constant body velocity over
/// the sweep (as KISS-ICP's deskewing with the constant-velocity model, or an IMU propagation).

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/config.hpp"
#include "core/measurements.hpp"
#include "core/se3.hpp"

namespace fieldslam::frontends::lidar {

/// Options of Preprocess.
struct PreprocessOptions {
  double min_range_m = 0.5;    ///< Closer returns are dropped (sensor body, dust), m.
  double max_range_m = 100.0;  ///< Farther returns are dropped, m.
  bool deskew = true;          ///< Deskew with per-point time when the scan has it.

  void Visit(core::ConfigVisitor& v) {
    v.Field("min_range_m", min_range_m,
            core::Spec("m", "returns closer than this are dropped").Min(0.0));
    v.Field("max_range_m", max_range_m,
            core::Spec("m", "returns farther than this are dropped").Min(0.1));
    v.Field("deskew", deskew,
            core::Spec("", "deskew with per-point time when the scan carries it"));
  }
};

/// Points of one scan after preprocessing, with what was dropped.
struct PreprocessedScan {
  std::vector<Eigen::Vector3d> points;  ///< Kept points, LiDAR frame at the scan stamp, m.
  std::size_t num_input = 0;            ///< Returns in the scan.
  std::size_t num_non_finite = 0;       ///< Dropped for NaN/inf coordinates.
  std::size_t num_out_of_range = 0;     ///< Dropped by the range crop.
  bool deskewed = false;                ///< True when per-point time was applied.
  std::vector<double> time_s;           ///< Measurement time of each kept point after the
                                        ///< stamp, s (only for scans with per-point time).
};

/// Crops, drops non-finite returns and deskews with body twist `twist` (m/s, rad/s; none or
/// a scan without per-point time: no deskew).
PreprocessedScan Preprocess(const core::LidarScan& scan, const PreprocessOptions& options,
                            const std::optional<core::Vector6d>& twist);

}  // namespace fieldslam::frontends::lidar
