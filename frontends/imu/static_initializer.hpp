#pragma once
/// Static initialization from a still start: gravity direction, gyro bias and accel magnitude.
///
/// At rest the gyro measures its bias and the accelerometer the specific force
/// f = R_world_body^T (0, 0, |g|) + b_a (body = IMU frame, world ENU). Over a still window:
///   b_g = mean(w~),   z_body = mean(a~) / |mean(a~)|,   R_world_body z_body = e_z,
/// with yaw unobservable and set by the minimal rotation (Quaterniond::FromTwoVectors).
/// |mean(a~)| - |g| is the accel bias along gravity, the only component a still start observes.

#include <string>
#include <vector>

#include "core/measurements.hpp"
#include "core/preintegrated_imu.hpp"
#include "frontends/imu/imu_options.hpp"

namespace fieldslam::frontends::imu {

/// What a static initialization found, with its diagnostics.
struct StaticInitResult {
  bool success = false;  ///< True when the window was long and still enough.
  std::string reason;    ///< Why it failed (empty on success).
  Eigen::Quaterniond R_world_body = Eigen::Quaterniond::Identity();  ///< Tilt; yaw arbitrary.
  core::ImuBias bias;                                  ///< b_g = mean rate; b_a along gravity only.
  double accel_magnitude_mps2 = 0.0;                   ///< |mean specific force|, m/s^2.
  Eigen::Vector3d gyro_std = Eigen::Vector3d::Zero();  ///< Per-axis rate std, rad/s.
  Eigen::Vector3d accel_std = Eigen::Vector3d::Zero();  ///< Per-axis force std, m/s^2.
  int num_samples = 0;                                  ///< Finite samples in the window.
  core::Timestamp end_ns = 0;                           ///< Stamp of the last sample used, ns.
};

/// Initializes attitude and gyro bias from the first static_init_window_s of samples.
class StaticInitializer {
 public:
  explicit StaticInitializer(const ImuOptions& options) : options_(options) {}

  /// Uses the samples of the first window (from the first sample's stamp); non-finite samples
  /// are ignored. Fails with a reason when the window is short, sparse or not still.
  StaticInitResult Initialize(const std::vector<core::ImuSample>& samples) const;

 private:
  ImuOptions options_;
};

}  // namespace fieldslam::frontends::imu
