#include "frontends/imu/imu_gap_prior.hpp"

#include <Eigen/Cholesky>

namespace fieldslam::frontends::imu {

core::PreintegratedImu GapMotionPrior(core::Timestamp start_ns, core::Timestamp end_ns,
                                      const Eigen::Quaterniond& R_world_body_start,
                                      const core::ImuBias& bias, const ImuOptions& options) {
  core::PreintegratedImu m;
  m.start_ns = start_ns;
  m.end_ns = end_ns;
  m.dt_s = core::ToSeconds(end_ns - start_ns);
  m.bias_lin = bias;
  m.gravity_world = Eigen::Vector3d(0.0, 0.0, -options.gravity_magnitude);
  m.num_gaps = 1;
  const double T = m.dt_s;
  const Eigen::Vector3d up_body =
      R_world_body_start.conjugate() * Eigen::Vector3d(0.0, 0.0, options.gravity_magnitude);
  m.delta_velocity = up_body * T;
  m.delta_position = 0.5 * up_body * T * T;
  const Eigen::Matrix3d I = Eigen::Matrix3d::Identity();
  const double qa2 = options.gap_accel_noise_density * options.gap_accel_noise_density;
  const double qy2 = options.gap_yaw_noise_density * options.gap_yaw_noise_density;
  const double qt2 = options.gap_tilt_noise_density * options.gap_tilt_noise_density;
  const Eigen::Matrix3d uu = up_body.normalized() * up_body.normalized().transpose();
  m.covariance.block<3, 3>(0, 0) = T * (qy2 * uu + qt2 * (I - uu));
  m.covariance.block<3, 3>(3, 3) = qa2 * T * I;
  m.covariance.block<3, 3>(3, 6) = qa2 * 0.5 * T * T * I;
  m.covariance.block<3, 3>(6, 3) = qa2 * 0.5 * T * T * I;
  m.covariance.block<3, 3>(6, 6) = qa2 * T * T * T / 3.0 * I;
  m.covariance.block<3, 3>(9, 9) = options.gyro_random_walk * options.gyro_random_walk * T * I;
  m.covariance.block<3, 3>(12, 12) = options.accel_random_walk * options.accel_random_walk * T * I;
  return m;
}

bool HasPositiveDefiniteCovariance(const core::PreintegratedImu& m) {
  if (!m.covariance.allFinite()) return false;
  const Eigen::LLT<core::PreintegratedImu::Matrix15d> llt(m.covariance);
  return llt.info() == Eigen::Success;
}

void AddWithinStepNoise(core::PreintegratedImu& m, const ImuOptions& options) {
  const double T = m.dt_s;
  const double qa2 = options.accel_noise_density * options.accel_noise_density;
  const double qg2 = options.gyro_noise_density * options.gyro_noise_density;
  for (int k = 0; k < 3; ++k) {
    m.covariance(k, k) += qg2 * T;
    m.covariance(3 + k, 3 + k) += qa2 * T;
    m.covariance(6 + k, 6 + k) += qa2 * T * T * T / 3.0;
  }
}

}  // namespace fieldslam::frontends::imu
