#include "core/se3.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/error.hpp"

namespace fieldslam::core {

namespace {
constexpr double kSmallAngle = 1e-8;
}

Eigen::Matrix3d Hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return W;
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& W) { return {W(2, 1), W(0, 2), W(1, 0)}; }

Eigen::Quaterniond ExpSO3(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  if (theta < kSmallAngle) {
    // Second-order Taylor expansion, then normalization.
    Eigen::Quaterniond q(1.0 - theta * theta / 8.0, 0.5 * phi.x(), 0.5 * phi.y(), 0.5 * phi.z());
    return q.normalized();
  }
  const double half = 0.5 * theta;
  const Eigen::Vector3d axis = phi / theta;
  const double s = std::sin(half);
  return Eigen::Quaterniond(std::cos(half), s * axis.x(), s * axis.y(), s * axis.z());
}

Eigen::Vector3d LogSO3(const Eigen::Quaterniond& q_in) {
  Eigen::Quaterniond q = q_in.normalized();
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation, angle in [0, pi]
  const Eigen::Vector3d v = q.vec();
  const double sin_half = v.norm();
  if (sin_half < kSmallAngle) {
    return 2.0 * v / q.w();  // 2 atan(s / w) / s ~= 2 / w near zero
  }
  const double theta = 2.0 * std::atan2(sin_half, q.w());
  return theta * v / sin_half;
}

double AngleOf(const Eigen::Quaterniond& q) {
  Eigen::Quaterniond n = q.normalized();
  return 2.0 * std::atan2(n.vec().norm(), std::abs(n.w()));
}

Eigen::Matrix3d RightJacobianSO3(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d W = Hat(phi);
  if (theta < 1e-5) {
    return Eigen::Matrix3d::Identity() - 0.5 * W + W * W / 6.0;
  }
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() - (1.0 - std::cos(theta)) / t2 * W +
         (theta - std::sin(theta)) / (t2 * theta) * W * W;
}

Eigen::Matrix3d RightJacobianInverseSO3(const Eigen::Vector3d& phi) {
  const double theta = phi.norm();
  const Eigen::Matrix3d W = Hat(phi);
  if (theta < 1e-5) {
    return Eigen::Matrix3d::Identity() + 0.5 * W + W * W / 12.0;
  }
  const double t2 = theta * theta;
  return Eigen::Matrix3d::Identity() + 0.5 * W +
         (1.0 / t2 - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta))) * W * W;
}

Eigen::Matrix3d LeftJacobianSO3(const Eigen::Vector3d& phi) { return RightJacobianSO3(-phi); }

Eigen::Matrix3d LeftJacobianInverseSO3(const Eigen::Vector3d& phi) {
  return RightJacobianInverseSO3(-phi);
}

SE3::SE3(const Eigen::Quaterniond& q, const Eigen::Vector3d& t)
    : rotation(q.normalized()), translation(t) {}

SE3::SE3(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) : translation(t) {
  // Orthonormalize through the SVD so slightly non-orthogonal input (text files) is safe.
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d Rn = svd.matrixU() * svd.matrixV().transpose();
  if (Rn.determinant() < 0.0) {
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = -1.0;
    Rn = svd.matrixU() * D * svd.matrixV().transpose();
  }
  rotation = Eigen::Quaterniond(Rn).normalized();
}

SE3 SE3::FromMatrix(const Eigen::Matrix4d& T) {
  return SE3(Eigen::Matrix3d(T.topLeftCorner<3, 3>()), Eigen::Vector3d(T.topRightCorner<3, 1>()));
}

Eigen::Matrix4d SE3::Matrix() const {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = rotation.toRotationMatrix();
  T.topRightCorner<3, 1>() = translation;
  return T;
}

Eigen::Matrix<double, 3, 4> SE3::Matrix3x4() const { return Matrix().topRows<3>(); }

SE3 SE3::Inverse() const {
  const Eigen::Quaterniond q_inv = rotation.conjugate();
  return SE3(q_inv, -(q_inv * translation));
}

SE3 SE3::operator*(const SE3& o) const {
  return SE3(rotation * o.rotation, translation + rotation * o.translation);
}

Eigen::Vector3d SE3::operator*(const Eigen::Vector3d& p) const {
  return rotation * p + translation;
}

Matrix6d SE3::Adjoint() const {
  const Eigen::Matrix3d R = rotation.toRotationMatrix();
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = R;
  A.topRightCorner<3, 3>() = Hat(translation) * R;
  A.bottomRightCorner<3, 3>() = R;
  return A;
}

SE3 ExpSE3(const Vector6d& xi) {
  const Eigen::Vector3d rho = xi.head<3>();
  const Eigen::Vector3d phi = xi.tail<3>();
  return SE3(ExpSO3(phi), LeftJacobianSO3(phi) * rho);
}

Vector6d LogSE3(const SE3& T) {
  const Eigen::Vector3d phi = LogSO3(T.rotation);
  Vector6d xi;
  xi.head<3>() = LeftJacobianInverseSO3(phi) * T.translation;
  xi.tail<3>() = phi;
  return xi;
}

SE3 Interpolate(const SE3& a, const SE3& b, double s) {
  const Eigen::Vector3d dphi = LogSO3(a.rotation.conjugate() * b.rotation);
  return SE3(a.rotation * ExpSO3(s * dphi), (1.0 - s) * a.translation + s * b.translation);
}

Eigen::Quaterniond AverageRotations(const std::vector<Eigen::Quaterniond>& rotations,
                                    const std::vector<double>& weights) {
  if (rotations.empty()) ThrowInvalidArgument("AverageRotations: no rotations given");
  if (!weights.empty() && weights.size() != rotations.size()) {
    ThrowInvalidArgument("AverageRotations: weights and rotations differ in length");
  }
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (std::size_t i = 0; i < rotations.size(); ++i) {
    const Eigen::Vector4d q = rotations[i].normalized().coeffs();
    M += (weights.empty() ? 1.0 : weights[i]) * q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(M);
  const Eigen::Vector4d v = eig.eigenvectors().col(3);  // largest eigenvalue last
  Eigen::Quaterniond q(v(3), v(0), v(1), v(2));
  // Keep the hemisphere of the first input so the result is continuous with it.
  if (q.coeffs().dot(rotations.front().coeffs()) < 0.0) q.coeffs() = -q.coeffs();
  return q.normalized();
}

SE3 AveragePoses(const std::vector<SE3>& poses, const std::vector<double>& weights) {
  if (poses.empty()) ThrowInvalidArgument("AveragePoses: no poses given");
  std::vector<Eigen::Quaterniond> qs;
  qs.reserve(poses.size());
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  double wsum = 0.0;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const double w = weights.empty() ? 1.0 : weights.at(i);
    qs.push_back(poses[i].rotation);
    t += w * poses[i].translation;
    wsum += w;
  }
  if (!(wsum > 0.0)) ThrowInvalidArgument("AveragePoses: weights must sum to a positive value");
  return SE3(AverageRotations(qs, weights), t / wsum);
}

SE3 InterpolateKnots(const std::vector<SE3>& knots, double s) {
  const int n = static_cast<int>(knots.size()) - 1;
  const double u = std::clamp(s, 0.0, 1.0) * n;
  const int k = std::min(n - 1, static_cast<int>(u));
  return Interpolate(knots[k], knots[k + 1], u - k);
}

}  // namespace fieldslam::core
