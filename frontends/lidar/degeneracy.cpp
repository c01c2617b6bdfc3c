#include "frontends/lidar/degeneracy.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

namespace fieldslam::frontends::lidar {

core::Matrix6d HessianModes::Scale() const {
  core::Matrix6d S = core::Matrix6d::Identity();
  S.bottomRightCorner<3, 3>() *= 1.0 / range_scale_m;
  return S;
}

HessianModes AnalyzeModes(const core::Matrix6d& hessian, std::size_t count, double range2_sum) {
  HessianModes modes;
  const double n = static_cast<double>(std::max<std::size_t>(1, count));
  modes.range_scale_m = std::sqrt(std::max(range2_sum / n, 1e-6));
  const core::Matrix6d S = modes.Scale();
  const Eigen::SelfAdjointEigenSolver<core::Matrix6d> eig(S * hessian * S / n);
  modes.eigenvalues = eig.eigenvalues();
  modes.directions = eig.eigenvectors();
  return modes;
}

Eigen::Vector3d DegeneracyReport::WeakestTranslation() const {
  for (int i = 0; i < 6; ++i) {
    if (well_constrained[static_cast<std::size_t>(i)]) continue;
    const Eigen::Vector3d t = modes.directions.col(i).head<3>();
    return t.norm() > 1e-9 ? Eigen::Vector3d(t.normalized()) : Eigen::Vector3d::Zero();
  }
  return Eigen::Vector3d::Zero();
}

DegeneracyReport AnalyzeDegeneracy(const core::Matrix6d& hessian, const HessianSums& sums,
                                   double mode_fraction, double block_fraction) {
  DegeneracyReport report;
  if (sums.count == 0 || !(sums.range2_sum > 0.0) || !(sums.weight_sum > 0.0) ||
      !(sums.weighted_range2_sum > 0.0) || !hessian.allFinite())
    return report;
  report.modes = AnalyzeModes(hessian, sums.count, sums.range2_sum);
  report.degenerate = false;
  report.degenerate_modes = false;
  for (int i = 0; i < 6; ++i) {
    const bool ok = report.modes.eigenvalues[i] >= mode_fraction;
    report.well_constrained[static_cast<std::size_t>(i)] = ok;
    report.degenerate_modes = report.degenerate_modes || !ok;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> translation(hessian.topLeftCorner<3, 3>() /
                                                                   sums.weight_sum);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> rotation(hessian.bottomRightCorner<3, 3>() /
                                                                sums.weighted_range2_sum);
  report.translation_eigenvalues = translation.eigenvalues();
  report.translation_directions = translation.eigenvectors();
  report.rotation_eigenvalues = rotation.eigenvalues();
  report.rotation_directions = rotation.eigenvectors();
  for (int i = 0; i < 3; ++i) {
    report.translation_well_constrained[i] = report.translation_eigenvalues[i] >= block_fraction;
    report.rotation_well_constrained[i] = report.rotation_eigenvalues[i] >= block_fraction;
    report.degenerate = report.degenerate || !report.translation_well_constrained[i] ||
                        !report.rotation_well_constrained[i];
  }
  return report;
}

core::Matrix6d ProjectOntoModes(const core::Matrix6d& info, const HessianModes& m,
                                const std::array<bool, 6>& keep, double floor_translation_m,
                                double floor_rotation_rad) {
  const core::Matrix6d S = m.Scale();
  const core::Matrix6d info_y = S * info * S;  // x = S y
  const double st = floor_translation_m;
  const double sr = floor_rotation_rad * m.range_scale_m;
  core::Matrix6d kept = core::Matrix6d::Zero();
  for (int i = 0; i < 6; ++i) {
    const core::Vector6d v = m.directions.col(i);
    if (keep[static_cast<std::size_t>(i)]) {
      kept += v * (v.dot(info_y * v)) * v.transpose();
      continue;
    }
    if (st > 0.0) {
      const double s2 = v.head<3>().squaredNorm() * st * st + v.tail<3>().squaredNorm() * sr * sr;
      kept += v * v.transpose() / s2;
    }
  }
  const core::Matrix6d S_inv = S.inverse();
  return S_inv * kept * S_inv;
}

}  // namespace fieldslam::frontends::lidar
