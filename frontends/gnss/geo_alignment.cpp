#include "frontends/gnss/geo_alignment.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <cmath>

namespace fieldslam::frontends::gnss {

AlignmentFit FitAlignment(const std::vector<Eigen::Vector3d>& p_world,
                          const std::vector<Eigen::Vector3d>& p_geo, bool yaw_only) {
  AlignmentFit fit;
  const std::size_t n = std::min(p_world.size(), p_geo.size());
  if (n < 3) return fit;
  Eigen::Vector3d mean_w = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_g = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    mean_w += p_world[i];
    mean_g += p_geo[i];
  }
  mean_w /= static_cast<double>(n);
  mean_g /= static_cast<double>(n);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  // sum (g - mg)(w - mw)^T
  for (std::size_t i = 0; i < n; ++i)
    cov += (p_geo[i] - mean_g) * (p_world[i] - mean_w).transpose();

  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  if (yaw_only) {
    // Maximize tr(Rz^T C_xy): yaw = atan2(C01 - C10... ) of the 2-D cross-covariance.
    const double s = cov(1, 0) - cov(0, 1);
    const double c = cov(0, 0) + cov(1, 1);
    if (std::hypot(s, c) < 1e-9) return fit;
    const double yaw = std::atan2(s, c);
    R = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  } else {
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::Vector3d sv = svd.singularValues();
    if (sv(1) < 1e-6 * std::max(1.0, sv(0))) return fit;  // collinear: rotation about the line free
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
    R = svd.matrixU() * D * svd.matrixV().transpose();
  }
  const Eigen::Vector3d t = mean_g - R * mean_w;
  double sse = 0.0;
  for (std::size_t i = 0; i < n; ++i) sse += (p_geo[i] - (R * p_world[i] + t)).squaredNorm();
  fit.T_geo_world = core::SE3(Eigen::Quaterniond(R).normalized(), t);
  fit.rms_m = std::sqrt(sse / static_cast<double>(n));
  fit.valid = std::isfinite(fit.rms_m);
  return fit;
}

}  // namespace fieldslam::frontends::gnss
