#pragma once
/// On-manifold IMU preintegration between keyframes (Forster et al., "On-Manifold Preintegration
/// for Real-Time Visual-Inertial Odometry", T-RO 2017).
///
/// Per step k of length dt, with bias-corrected rate w = w~_k - b_g and specific force
/// a = a~_k - b_a (body = IMU frame), the deltas advance as (eq. 35-37, with the specific force
/// rotated by the mid-step rotation M = dR Exp(w dt / 2) instead of dR, which removes the
/// first-order error of the velocity under rotation)
///   dp <- dp + dv dt + 1/2 M a dt^2,   dv <- dv + M a dt,   dR <- dR Exp(w dt),
/// their covariance Sigma of [dphi, dv, dp] as Sigma <- A Sigma A^T + B Q_a B^T + C Q_g C^T with
/// (eq. 62-63, Appendix A, re-derived for M)
///   A = [dR_k^T 0 0; -M [a]x E^T dt  I  0; -1/2 M [a]x E^T dt^2  dt I  I],  E = Exp(w dt / 2),
///   B = [0; M dt; 1/2 M dt^2],
///   C = [J_r(w dt) dt; -1/2 M [a]x J_r(w dt / 2) dt^2; -1/4 M [a]x J_r(w dt / 2) dt^3],
///   Q = sigma^2 / dt I (continuous densities of ImuOptions),
/// and the bias Jacobians by the recursions of Appendix B (with d(M a)/d b_g =
/// -M [a]x (E^T J_dR_bg - dt/2 J_r(w dt / 2))). The input w~_k, a~_k of a step is the mean of the
/// samples at its two ends (trapezoid on the inputs); the recursions and bias Jacobians are those
/// of this discrete scheme.
///
/// Steps are kept so the interval can be re-integrated at a new bias when the estimate moves
/// beyond the thresholds of ImuOptions (first-order correction is valid only near bias_lin).
/// Bad input never reaches the deltas: non-finite samples and non-increasing stamps are skipped
/// with a warning; a gap longer than max_sample_gap_s is bridged (inputs interpolated linearly)
/// and reported in the result and the log. A step longer than 10 ms (a bridged gap, a held last
/// sample) is split into equal parts: one step alone gives a rank-6 covariance of the nine deltas.
/// Gaps too long to bridge (ImuOptions::max_gap_s) are the frontend's to end (imu_frontend.hpp).

#include <vector>

#include "core/logger.hpp"
#include "core/measurements.hpp"
#include "core/preintegrated_imu.hpp"
#include "frontends/imu/imu_options.hpp"

namespace fieldslam::frontends::imu {

/// What happened to one sample handed to ImuPreintegrator::Integrate.
enum class SampleStatus {
  kIntegrated,           ///< The interval up to the sample was integrated.
  kBeforeStart,          ///< The sample precedes the interval start; kept as the hold value.
  kGapBridged,           ///< Integrated, but across a gap longer than max_sample_gap_s.
  kSkippedNonFinite,     ///< Skipped: a NaN or infinite component.
  kSkippedNonIncreasing  ///< Skipped: its stamp is not after the previous sample's.
};

/// Lower-case name of a status ("gap_bridged").
const char* ToString(SampleStatus status);

/// Preintegrates IMU samples over one keyframe interval at a time.
class ImuPreintegrator {
 public:
  /// One integration step: duration and raw (bias-uncorrected) mean inputs.
  struct Step {
    double dt_s = 0.0;                                ///< Step length, s.
    Eigen::Vector3d gyro = Eigen::Vector3d::Zero();   ///< Mean raw rate, rad/s.
    Eigen::Vector3d accel = Eigen::Vector3d::Zero();  ///< Mean raw specific force, m/s^2.
  };

  explicit ImuPreintegrator(const ImuOptions& options, core::LoggerPtr logger = core::NullLogger());

  /// Starts a new interval at `start_ns` integrated with `bias`. The last sample seen stays the
  /// value held from the start to the next sample. Usage per keyframe interval: Integrate the
  /// samples up to the keyframe stamp, IntegrateTo(stamp), take result(), Reset(stamp, bias).
  void Reset(core::Timestamp start_ns, const core::ImuBias& bias);

  /// Reset that also forgets the last sample: after a gap the samples before it hold nothing.
  void Restart(core::Timestamp start_ns, const core::ImuBias& bias);

  /// Integrates from the end of the interval so far up to the sample's stamp.
  SampleStatus Integrate(const core::ImuSample& sample);

  /// Integrates up to `end_ns` holding the last sample (for a keyframe between two samples).
  /// Earlier stamps than the end so far are ignored.
  void IntegrateTo(core::Timestamp end_ns);

  /// The measurement of the interval so far.
  const core::PreintegratedImu& result() const { return result_; }
  /// The measurement of [start, end_ns] without changing this interval: re-integrates the
  /// stored steps up to `end_ns` (splitting the step that spans it) when `end_ns` is before the
  /// end so far, or extends a copy holding the last sample when it is after. A stamp before the
  /// start gives the empty interval. This is what a prediction at an earlier stamp needs (the
  /// interval may already hold samples past it).
  core::PreintegratedImu ResultUntil(core::Timestamp end_ns) const;

  /// True when `bias` is farther from the linearization bias than the thresholds.
  bool NeedsReintegration(const core::ImuBias& bias) const;

  /// Re-integrates the stored steps of the interval at `bias` (becomes the new bias_lin).
  void Reintegrate(const core::ImuBias& bias);

  /// Re-integrates at `bias` when NeedsReintegration(bias); returns whether it did.
  bool ReintegrateIfNeeded(const core::ImuBias& bias);

  /// Steps of the current interval, in order.
  const std::vector<Step>& steps() const { return steps_; }

  /// The options in use.
  const ImuOptions& options() const { return options_; }

 private:
  void Propagate(const Step& step);
  void Advance(const Step& step);  // Propagate and keep, split when long
  void ClearDeltas(const core::ImuBias& bias);

  ImuOptions options_;
  core::LoggerPtr logger_;
  core::PreintegratedImu result_;
  std::vector<Step> steps_;
  bool has_previous_ = false;
  core::ImuSample previous_;
};

/// Preintegrates `samples` over [start_ns, end_ns] at `bias` in one call (for tests, benches and
/// offline use); samples outside the interval only serve as hold values.
core::PreintegratedImu Preintegrate(const std::vector<core::ImuSample>& samples,
                                    core::Timestamp start_ns, core::Timestamp end_ns,
                                    const core::ImuBias& bias, const ImuOptions& options,
                                    core::LoggerPtr logger = core::NullLogger());

}  // namespace fieldslam::frontends::imu
