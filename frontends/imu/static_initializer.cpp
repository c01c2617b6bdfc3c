#include "frontends/imu/static_initializer.hpp"

#include <cmath>
#include <string>

namespace fieldslam::frontends::imu {

StaticInitResult StaticInitializer::Initialize(const std::vector<core::ImuSample>& samples) const {
  StaticInitResult result;
  if (samples.empty()) {
    result.reason = "no IMU samples";
    return result;
  }
  const core::Timestamp window_end =
      samples.front().stamp_ns + core::FromSeconds(options_.static_init_window_s);
  Eigen::Vector3d sum_g = Eigen::Vector3d::Zero(), sum_a = Eigen::Vector3d::Zero();
  Eigen::Vector3d sq_g = Eigen::Vector3d::Zero(), sq_a = Eigen::Vector3d::Zero();
  int n = 0;
  for (const core::ImuSample& s : samples) {
    if (s.stamp_ns > window_end) break;
    if (!s.gyro.allFinite() || !s.accel.allFinite()) continue;
    sum_g += s.gyro;
    sum_a += s.accel;
    sq_g += s.gyro.cwiseAbs2();
    sq_a += s.accel.cwiseAbs2();
    result.end_ns = s.stamp_ns;
    ++n;
  }
  result.num_samples = n;
  const double covered_s = core::ToSeconds(result.end_ns - samples.front().stamp_ns);
  if (n < options_.static_init_min_samples) {
    result.reason = "only " + std::to_string(n) + " samples in the still window (need " +
                    std::to_string(options_.static_init_min_samples) + ")";
    return result;
  }
  if (covered_s < 0.9 * options_.static_init_window_s) {
    result.reason = "samples cover " + std::to_string(covered_s) + " s of the " +
                    std::to_string(options_.static_init_window_s) + " s still window";
    return result;
  }
  const double inv_n = 1.0 / n;
  const Eigen::Vector3d mean_g = sum_g * inv_n, mean_a = sum_a * inv_n;
  result.gyro_std = (sq_g * inv_n - mean_g.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  result.accel_std = (sq_a * inv_n - mean_a.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  if (result.gyro_std.maxCoeff() > options_.static_init_max_gyro_std) {
    result.reason = "not still: gyro std " + std::to_string(result.gyro_std.maxCoeff()) +
                    " rad/s above " + std::to_string(options_.static_init_max_gyro_std);
    return result;
  }
  if (result.accel_std.maxCoeff() > options_.static_init_max_accel_std) {
    result.reason = "not still: accel std " + std::to_string(result.accel_std.maxCoeff()) +
                    " m/s^2 above " + std::to_string(options_.static_init_max_accel_std);
    return result;
  }
  result.accel_magnitude_mps2 = mean_a.norm();
  if (!(result.accel_magnitude_mps2 > 0.5 * options_.gravity_magnitude)) {
    result.reason = "mean specific force " + std::to_string(result.accel_magnitude_mps2) +
                    " m/s^2 is far below gravity (free fall or bad units?)";
    return result;
  }
  const Eigen::Vector3d up_body = mean_a / result.accel_magnitude_mps2;
  result.R_world_body = Eigen::Quaterniond::FromTwoVectors(up_body, Eigen::Vector3d::UnitZ());
  result.bias.gyro = mean_g;
  result.bias.accel = (result.accel_magnitude_mps2 - options_.gravity_magnitude) * up_body;
  result.success = true;
  return result;
}

}  // namespace fieldslam::frontends::imu
