#include "frontends/imu/imu_preintegrator.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "core/se3.hpp"

namespace fieldslam::frontends::imu {

namespace {

using Matrix9d = Eigen::Matrix<double, 9, 9>;
using Matrix93d = Eigen::Matrix<double, 9, 3>;

constexpr double kMaxStepS = 0.01;  // longer steps are split (two periods at 200 Hz)

std::string StampText(core::Timestamp stamp_ns) {
  return "IMU sample at " + std::to_string(stamp_ns) + " ns";
}

}  // namespace

const char* ToString(SampleStatus status) {
  switch (status) {
    case SampleStatus::kIntegrated:
      return "integrated";
    case SampleStatus::kBeforeStart:
      return "before_start";
    case SampleStatus::kGapBridged:
      return "gap_bridged";
    case SampleStatus::kSkippedNonFinite:
      return "skipped_non_finite";
    case SampleStatus::kSkippedNonIncreasing:
      return "skipped_non_increasing";
  }
  return "unknown";
}

ImuPreintegrator::ImuPreintegrator(const ImuOptions& options, core::LoggerPtr logger)
    : options_(options), logger_(logger ? std::move(logger) : core::NullLogger()) {
  ClearDeltas(core::ImuBias{});
}

void ImuPreintegrator::ClearDeltas(const core::ImuBias& bias) {
  const core::Timestamp start_ns = result_.start_ns;
  const core::Timestamp end_ns = result_.end_ns;
  const int num_samples = result_.num_samples;
  const int num_skipped = result_.num_skipped;
  const int num_gaps = result_.num_gaps;
  result_ = core::PreintegratedImu{};
  result_.bias_lin = bias;
  result_.gravity_world = Eigen::Vector3d(0.0, 0.0, -options_.gravity_magnitude);
  // Keep the bookkeeping of the interval; Reset starts a new one.
  result_.start_ns = start_ns;
  result_.end_ns = end_ns;
  result_.num_samples = num_samples;
  result_.num_skipped = num_skipped;
  result_.num_gaps = num_gaps;
}

void ImuPreintegrator::Reset(core::Timestamp start_ns, const core::ImuBias& bias) {
  if (has_previous_ && start_ns < previous_.stamp_ns) {
    logger_->Warn("IMU preintegration restarted at " + std::to_string(start_ns) +
                  " ns, before the last sample (" + std::to_string(previous_.stamp_ns) +
                  " ns): samples after the keyframe went into the previous interval");
  }
  result_ = core::PreintegratedImu{};
  result_.start_ns = start_ns;
  result_.end_ns = start_ns;
  ClearDeltas(bias);
  steps_.clear();
}

void ImuPreintegrator::Restart(core::Timestamp start_ns, const core::ImuBias& bias) {
  has_previous_ = false;
  Reset(start_ns, bias);
}

SampleStatus ImuPreintegrator::Integrate(const core::ImuSample& sample) {
  if (!sample.gyro.allFinite() || !sample.accel.allFinite()) {
    ++result_.num_skipped;
    logger_->Warn(StampText(sample.stamp_ns) + " skipped: non-finite gyro or accel value");
    return SampleStatus::kSkippedNonFinite;
  }
  if (has_previous_ && sample.stamp_ns <= previous_.stamp_ns) {
    ++result_.num_skipped;
    logger_->Warn(StampText(sample.stamp_ns) + " skipped: stamp not after the previous sample (" +
                  std::to_string(previous_.stamp_ns) + " ns)");
    return SampleStatus::kSkippedNonIncreasing;
  }
  if (sample.stamp_ns <= result_.end_ns) {
    previous_ = sample;
    has_previous_ = true;
    return SampleStatus::kBeforeStart;
  }

  SampleStatus status = SampleStatus::kIntegrated;
  Step step;
  step.dt_s = core::ToSeconds(sample.stamp_ns - result_.end_ns);
  if (has_previous_) {
    const core::Timestamp gap_ns = sample.stamp_ns - previous_.stamp_ns;
    if (core::ToSeconds(gap_ns) > options_.max_sample_gap_s) {
      ++result_.num_gaps;
      status = SampleStatus::kGapBridged;
      logger_->Warn(StampText(sample.stamp_ns) + ": gap of " +
                    std::to_string(core::ToSeconds(gap_ns)) +
                    " s since the previous sample bridged by interpolation");
    }
    // Inputs at the step start, interpolated between the previous sample and this one.
    const double s = std::max(0.0, static_cast<double>(result_.end_ns - previous_.stamp_ns) /
                                       static_cast<double>(gap_ns));
    const Eigen::Vector3d gyro_0 = previous_.gyro + s * (sample.gyro - previous_.gyro);
    const Eigen::Vector3d accel_0 = previous_.accel + s * (sample.accel - previous_.accel);
    step.gyro = 0.5 * (gyro_0 + sample.gyro);
    step.accel = 0.5 * (accel_0 + sample.accel);
  } else {
    step.gyro = sample.gyro;  // nothing earlier: hold this sample back to the start
    step.accel = sample.accel;
  }
  Advance(step);
  ++result_.num_samples;
  result_.end_ns = sample.stamp_ns;
  result_.dt_s = core::ToSeconds(result_.end_ns - result_.start_ns);
  previous_ = sample;
  has_previous_ = true;
  return status;
}

void ImuPreintegrator::IntegrateTo(core::Timestamp end_ns) {
  if (end_ns <= result_.end_ns) return;
  if (!has_previous_) {
    logger_->Warn("IMU preintegration to " + std::to_string(end_ns) +
                  " ns: no sample to hold, interval left short");
    return;
  }
  Step step;
  step.dt_s = core::ToSeconds(end_ns - result_.end_ns);
  step.gyro = previous_.gyro;
  step.accel = previous_.accel;
  if (step.dt_s > options_.max_sample_gap_s) {
    ++result_.num_gaps;
    logger_->Warn("IMU preintegration to " + std::to_string(end_ns) + " ns: last sample held for " +
                  std::to_string(step.dt_s) + " s");
  }
  Advance(step);
  result_.end_ns = end_ns;
  result_.dt_s = core::ToSeconds(result_.end_ns - result_.start_ns);
}

core::PreintegratedImu ImuPreintegrator::ResultUntil(core::Timestamp end_ns) const {
  if (end_ns >= result_.end_ns) {
    ImuPreintegrator extended(options_, core::NullLogger());
    extended.result_ = result_;
    extended.has_previous_ = has_previous_;
    extended.previous_ = previous_;
    extended.IntegrateTo(end_ns);
    return extended.result_;
  }
  ImuPreintegrator partial(options_, core::NullLogger());
  partial.result_.start_ns = result_.start_ns;
  partial.ClearDeltas(result_.bias_lin);
  const core::Timestamp until_ns = std::max(end_ns, result_.start_ns);
  const double until_s = core::ToSeconds(until_ns - result_.start_ns);
  double t_s = 0.0;
  for (const Step& step : steps_) {
    if (t_s >= until_s) break;
    Step part = step;
    part.dt_s = std::min(step.dt_s, until_s - t_s);
    partial.Propagate(part);
    t_s += step.dt_s;
  }
  partial.result_.end_ns = until_ns;
  partial.result_.dt_s = until_s;
  partial.result_.num_skipped = result_.num_skipped;
  partial.result_.num_gaps = result_.num_gaps;
  return partial.result_;
}

bool ImuPreintegrator::NeedsReintegration(const core::ImuBias& bias) const {
  return (bias.gyro - result_.bias_lin.gyro).norm() > options_.reintegration_gyro_bias_threshold ||
         (bias.accel - result_.bias_lin.accel).norm() > options_.reintegration_accel_bias_threshold;
}

bool ImuPreintegrator::ReintegrateIfNeeded(const core::ImuBias& bias) {
  if (!NeedsReintegration(bias)) return false;
  Reintegrate(bias);
  return true;
}

void ImuPreintegrator::Reintegrate(const core::ImuBias& bias) {
  ClearDeltas(bias);
  for (const Step& step : steps_) Propagate(step);
  result_.dt_s = core::ToSeconds(result_.end_ns - result_.start_ns);
}

void ImuPreintegrator::Advance(const Step& step) {
  const int parts = std::max(1, static_cast<int>(std::ceil(step.dt_s / kMaxStepS)));
  Step part = step;
  part.dt_s = step.dt_s / parts;
  for (int k = 0; k < parts; ++k) {
    Propagate(part);
    steps_.push_back(part);
  }
}

void ImuPreintegrator::Propagate(const Step& step) {
  const double dt = step.dt_s;
  if (!(dt > 0.0)) return;
  const double dt2 = dt * dt;
  const Eigen::Vector3d w = step.gyro - result_.bias_lin.gyro;
  const Eigen::Vector3d a = step.accel - result_.bias_lin.accel;
  const Eigen::Matrix3d dR = result_.delta_rotation.toRotationMatrix();
  const Eigen::Vector3d phi = w * dt;
  const Eigen::Quaterniond dR_step = core::ExpSO3(phi);
  const Eigen::Matrix3d dR_step_T = dR_step.toRotationMatrix().transpose();
  const Eigen::Matrix3d Jr = core::RightJacobianSO3(phi);
  // Mid-step rotation M = dR Exp(phi / 2) carries the specific force of the step.
  const Eigen::Matrix3d E_half = core::ExpSO3(0.5 * phi).toRotationMatrix();
  const Eigen::Matrix3d Jr_half = core::RightJacobianSO3(0.5 * phi);
  const Eigen::Matrix3d M = dR * E_half;
  const Eigen::Matrix3d M_a_hat = M * core::Hat(a);
  const Eigen::Vector3d M_a = M * a;

  // Covariance of [dphi, dv, dp], discrete noise sigma^2 / dt, by blocks of
  // A = [F 0 0; G I 0; H dt*I I]: T = A Sigma, then T A^T.
  const Eigen::Matrix3d& F = dR_step_T;
  const Eigen::Matrix3d G = -M_a_hat * E_half.transpose() * dt;
  const Eigen::Matrix3d H = 0.5 * dt * G;
  const Matrix9d sigma = result_.covariance.topLeftCorner<9, 9>();
  Matrix9d T;
  T.topRows<3>() = F * sigma.topRows<3>();
  T.middleRows<3>(3) = G * sigma.topRows<3>() + sigma.middleRows<3>(3);
  T.bottomRows<3>() = H * sigma.topRows<3>() + dt * sigma.middleRows<3>(3) + sigma.bottomRows<3>();
  Matrix9d next;
  next.leftCols<3>() = T.leftCols<3>() * F.transpose();
  next.middleCols<3>(3) = T.leftCols<3>() * G.transpose() + T.middleCols<3>(3);
  next.rightCols<3>() =
      T.leftCols<3>() * H.transpose() + dt * T.middleCols<3>(3) + T.rightCols<3>();
  // Accel noise B = [0; M dt; 1/2 M dt^2] with M orthonormal: B B^T needs no product.
  const double var_a = options_.accel_noise_density * options_.accel_noise_density / dt;
  const Eigen::Matrix3d I3 = Eigen::Matrix3d::Identity();
  next.block<3, 3>(3, 3) += var_a * dt2 * I3;
  next.block<3, 3>(3, 6) += var_a * 0.5 * dt2 * dt * I3;
  next.block<3, 3>(6, 3) += var_a * 0.5 * dt2 * dt * I3;
  next.block<3, 3>(6, 6) += var_a * 0.25 * dt2 * dt2 * I3;
  // Gyro noise C = [J_r dt; c; c dt / 2], c = -1/2 M [a]x J_r(w dt / 2) dt^2.
  const double var_g = options_.gyro_noise_density * options_.gyro_noise_density / dt;
  Matrix93d C;
  C.topRows<3>() = Jr * dt;
  C.middleRows<3>(3) = -0.5 * dt2 * M_a_hat * Jr_half;
  C.bottomRows<3>() = 0.5 * dt * C.middleRows<3>(3);
  next.noalias() += var_g * C * C.transpose();
  result_.covariance.topLeftCorner<9, 9>() = next;

  // Bias Jacobians (Forster Appendix B with the mid-step rotation), from the values before the
  // step: d(M a)/d b_g = -M [a]x (E_half^T J_dR_bg - dt/2 J_r(phi/2)), d(M a)/d b_a = -M.
  const Eigen::Matrix3d dMa_dbg =
      -M_a_hat * (E_half.transpose() * result_.J_dR_bg - 0.5 * dt * Jr_half);
  result_.J_dp_ba += result_.J_dv_ba * dt - 0.5 * M * dt2;
  result_.J_dp_bg += result_.J_dv_bg * dt + 0.5 * dMa_dbg * dt2;
  result_.J_dv_ba -= M * dt;
  result_.J_dv_bg += dMa_dbg * dt;
  result_.J_dR_bg = dR_step_T * result_.J_dR_bg - Jr * dt;

  // Deltas, position first: it uses the velocity before the step.
  result_.delta_position += result_.delta_velocity * dt + 0.5 * M_a * dt2;
  result_.delta_velocity += M_a * dt;
  result_.delta_rotation = (result_.delta_rotation * dR_step).normalized();

  // Bias random walk over the integrated time so far.
  result_.dt_s += dt;
  const double t = result_.dt_s;
  result_.covariance.block<3, 3>(9, 9) =
      Eigen::Matrix3d::Identity() * options_.gyro_random_walk * options_.gyro_random_walk * t;
  result_.covariance.block<3, 3>(12, 12) =
      Eigen::Matrix3d::Identity() * options_.accel_random_walk * options_.accel_random_walk * t;
}

core::PreintegratedImu Preintegrate(const std::vector<core::ImuSample>& samples,
                                    core::Timestamp start_ns, core::Timestamp end_ns,
                                    const core::ImuBias& bias, const ImuOptions& options,
                                    core::LoggerPtr logger) {
  ImuPreintegrator preintegrator(options, std::move(logger));
  preintegrator.Reset(start_ns, bias);
  for (const core::ImuSample& sample : samples) {
    if (sample.stamp_ns > end_ns) break;
    preintegrator.Integrate(sample);
  }
  preintegrator.IntegrateTo(end_ns);
  return preintegrator.result();
}

}  // namespace fieldslam::frontends::imu
