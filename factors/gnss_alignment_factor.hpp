#pragma once
/// A GNSS position against the estimator's world through an estimated world-to-geo alignment
/// and GNSS-to-sensor time offset.
///
/// Parameters (factors/parameter_layout.hpp): keyframe poses T_world_a, T_world_b [t q] (7), the
/// alignment block A and the time offset dt (1, s). A has one of two forms:
///   - full: [t q] (7, PoseManifold), T_geo_world with any rotation (no gravity in the world:
///     LiDAR-only or odometry-only runs);
///   - yaw:  [tx ty tz yaw] (4, Euclidean), T_geo_world = (Rz(yaw), t), for gravity-aligned
///     worlds (IMU runs), where roll and pitch are already fixed by gravity.
/// The fix was taken at t_fix on the receiver clock, i.e. at tau = t_fix + dt on the sensor
/// clock. With s = (tau - t_a) / (t_b - t_a) the antenna position in the world is the linear
/// interpolation
///   p_world = (1 - s) (t_a + R_a l) + s (t_b + R_b l),   l = lever arm in the body,
/// (s outside [0, 1] extrapolates; the estimator brackets tau with keyframes when it can), and
///   r = S (R_geo_world p_world + t_geo_world - p_geo),   S = sqrt_information (3x3).
/// When a fix coincides with one keyframe the one-pose form uses p_world = t + R l and has no
/// dt block. The scaled forms (kScaled) take one more block, the geo-frame's scale k (1), and
/// use k R_geo_world p_world + t_geo_world: a log already projected to a map grid (UTM,
/// Mercator) measures distances with the projection's scale factor, not in metres on the
/// ground. Autodiff.

#include <ceres/autodiff_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "factors/parameter_layout.hpp"

namespace fieldslam::factors {

inline constexpr int kFullAlignmentSize = 7;  ///< [t q] alignment block.
inline constexpr int kYawAlignmentSize = 4;   ///< [tx ty tz yaw] alignment block.

namespace detail {
/// R_geo_world * p + t_geo_world for either alignment form.
template <int kAlignSize, typename T>
Eigen::Matrix<T, 3, 1> ApplyAlignment(const T* const a, const Eigen::Matrix<T, 3, 1>& p) {
  const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(a);
  if constexpr (kAlignSize == kFullAlignmentSize) {
    const Eigen::Map<const Eigen::Quaternion<T>> q(a + 3);
    return q * p + t;
  } else {
    using std::cos;
    using std::sin;
    const T c = cos(a[3]);
    const T s = sin(a[3]);
    return Eigen::Matrix<T, 3, 1>(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z()) + t;
  }
}

template <typename T>
Eigen::Matrix<T, 3, 1> AntennaInWorld(const T* const pose, const Eigen::Vector3d& lever) {
  const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t(pose);
  const Eigen::Map<const Eigen::Quaternion<T>> q(pose + 3);
  return t + q * lever.template cast<T>();
}
}  // namespace detail

/// The interpolated form: a fix between two keyframes, with a time-offset block.
template <int kAlignSize, bool kScaled = false>
class GnssInterpolatedFactor {
 public:
  /// `tau_a_s`: t_fix - t_a in seconds (before dt); `interval_s`: t_b - t_a (> 0).
  GnssInterpolatedFactor(const Eigen::Vector3d& p_geo, const Eigen::Vector3d& lever_arm,
                         const Eigen::Matrix3d& sqrt_information, double tau_a_s, double interval_s)
      : p_geo_(p_geo),
        lever_arm_(lever_arm),
        sqrt_information_(sqrt_information),
        tau_a_s_(tau_a_s),
        interval_s_(interval_s) {}

  template <typename T>
  bool operator()(const T* const pose_a, const T* const pose_b, const T* const alignment,
                  const T* const dt, T* residuals_ptr) const {
    return Residual(pose_a, pose_b, alignment, dt, T(1.0), residuals_ptr);
  }

  template <typename T>
  bool operator()(const T* const pose_a, const T* const pose_b, const T* const alignment,
                  const T* const dt, const T* const scale, T* residuals_ptr) const {
    return Residual(pose_a, pose_b, alignment, dt, scale[0], residuals_ptr);
  }

  /// A new cost function; ownership goes to whoever adds it (the backend keeps it shared).
  static ceres::CostFunction* Create(const Eigen::Vector3d& p_geo, const Eigen::Vector3d& lever_arm,
                                     const Eigen::Matrix3d& sqrt_information, double tau_a_s,
                                     double interval_s) {
    auto* f = new GnssInterpolatedFactor(p_geo, lever_arm, sqrt_information, tau_a_s, interval_s);
    if constexpr (kScaled) {
      return new ceres::AutoDiffCostFunction<GnssInterpolatedFactor, 3, kPoseSize, kPoseSize,
                                             kAlignSize, 1, 1>(f);
    } else {
      return new ceres::AutoDiffCostFunction<GnssInterpolatedFactor, 3, kPoseSize, kPoseSize,
                                             kAlignSize, 1>(f);
    }
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Eigen::Vector3d p_geo_;
  const Eigen::Vector3d lever_arm_;
  const Eigen::Matrix3d sqrt_information_;
  template <typename T>
  bool Residual(const T* const pose_a, const T* const pose_b, const T* const alignment,
                const T* const dt, const T& scale, T* residuals_ptr) const {
    const T s = (T(tau_a_s_) + dt[0]) / T(interval_s_);
    const Eigen::Matrix<T, 3, 1> p_world =
        (T(1.0) - s) * detail::AntennaInWorld(pose_a, lever_arm_) +
        s * detail::AntennaInWorld(pose_b, lever_arm_);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residuals_ptr);
    r = sqrt_information_.template cast<T>() *
        (detail::ApplyAlignment<kAlignSize>(alignment, Eigen::Matrix<T, 3, 1>(scale * p_world)) -
         p_geo_.template cast<T>());
    return true;
  }

  const double tau_a_s_;
  const double interval_s_;
};

/// The one-pose form: a fix at a keyframe's stamp (no time-offset block).
template <int kAlignSize, bool kScaled = false>
class GnssAtPoseFactor {
 public:
  GnssAtPoseFactor(const Eigen::Vector3d& p_geo, const Eigen::Vector3d& lever_arm,
                   const Eigen::Matrix3d& sqrt_information)
      : p_geo_(p_geo), lever_arm_(lever_arm), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* const pose, const T* const alignment, T* residuals_ptr) const {
    return Residual(pose, alignment, T(1.0), residuals_ptr);
  }

  template <typename T>
  bool operator()(const T* const pose, const T* const alignment, const T* const scale,
                  T* residuals_ptr) const {
    return Residual(pose, alignment, scale[0], residuals_ptr);
  }

  /// A new cost function; ownership goes to whoever adds it.
  static ceres::CostFunction* Create(const Eigen::Vector3d& p_geo, const Eigen::Vector3d& lever_arm,
                                     const Eigen::Matrix3d& sqrt_information) {
    auto* f = new GnssAtPoseFactor(p_geo, lever_arm, sqrt_information);
    if constexpr (kScaled) {
      return new ceres::AutoDiffCostFunction<GnssAtPoseFactor, 3, kPoseSize, kAlignSize, 1>(f);
    } else {
      return new ceres::AutoDiffCostFunction<GnssAtPoseFactor, 3, kPoseSize, kAlignSize>(f);
    }
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Eigen::Vector3d p_geo_;
  const Eigen::Vector3d lever_arm_;
  const Eigen::Matrix3d sqrt_information_;

  template <typename T>
  bool Residual(const T* const pose, const T* const alignment, const T& scale,
                T* residuals_ptr) const {
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residuals_ptr);
    const Eigen::Matrix<T, 3, 1> p_world = scale * detail::AntennaInWorld(pose, lever_arm_);
    r = sqrt_information_.template cast<T>() *
        (detail::ApplyAlignment<kAlignSize>(alignment, p_world) - p_geo_.template cast<T>());
    return true;
  }
};

}  // namespace fieldslam::factors
