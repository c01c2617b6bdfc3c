#include "mappers/vegetation/tree_rays.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace fieldslam::mappers::vegetation {
namespace {

/// Observed range minus the range where the ray meets the circle x = (cx, cy, r).
double AlongRay(const Eigen::Vector2d& p, const Eigen::Vector2d& s, const Eigen::Vector3d& x) {
  const Eigen::Vector2d d = p - s;
  const double range = d.norm();
  if (range < 1e-9) return 0.0;
  const Eigen::Vector2d u = d / range, sc = s - x.head<2>();
  const double b = u.dot(sc), disc = b * b - (sc.squaredNorm() - x.z() * x.z());
  if (disc < 0.0) return (p - x.head<2>()).norm() - x.z();
  return range - (-b - std::sqrt(disc));
}

double Cost(const std::vector<Eigen::Vector2d>& p, const std::vector<Eigen::Vector2d>& s,
            const Eigen::Vector3d& x, double gate) {
  double c = 0.0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e = AlongRay(p[i], s[i], x);
    c += std::abs(e) < gate ? e * e : gate * gate;
  }
  return c;
}

/// d AlongRay / d (cx, cy, r), numeric: the intersection's derivative is not worth it.
Eigen::Vector3d Jacobian(const Eigen::Vector2d& p, const Eigen::Vector2d& s,
                         const Eigen::Vector3d& x, double e) {
  Eigen::Vector3d J;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d y = x;
    y[k] += 1e-6;
    J[k] = (AlongRay(p, s, y) - e) / 1e-6;
  }
  return J;
}

/// Standard error of the radius at `x`: s^2 (J^T J)^-1 over the returns within the gate, s^2 their
/// mean squared residual (n - 3 degrees of freedom); NaN when the normal matrix is singular.
double RadiusSigma(const std::vector<Eigen::Vector2d>& p, const std::vector<Eigen::Vector2d>& s,
                   const Eigen::Vector3d& x, double gate) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  double sum2 = 0.0;
  std::size_t n = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double e = AlongRay(p[i], s[i], x);
    if (std::abs(e) >= gate) continue;
    const Eigen::Vector3d J = Jacobian(p[i], s[i], x, e);
    H += J * J.transpose();
    sum2 += e * e;
    ++n;
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
  if (n <= 3 || lu.rank() < 3) return std::numeric_limits<double>::quiet_NaN();
  const double var = sum2 / static_cast<double>(n - 3) * lu.inverse()(2, 2);
  return var >= 0.0 ? std::sqrt(var) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

CircleFit RefineCircleAlongRays(const std::vector<Eigen::Vector2d>& points,
                                const std::vector<Eigen::Vector2d>& origins, const CircleFit& start,
                                double gate_m) {
  CircleFit fit = start;
  if (points.size() < 3 || points.size() != origins.size() || !start.converged) return fit;
  Eigen::Vector3d x(start.center.x(), start.center.y(), start.radius_m);
  double lambda = 1e-3, current = Cost(points, origins, x, gate_m);
  for (int it = 0; it < 50; ++it) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < points.size(); ++i) {
      const double e = AlongRay(points[i], origins[i], x);
      if (std::abs(e) >= gate_m) continue;
      const Eigen::Vector3d J = Jacobian(points[i], origins[i], x, e);
      H += J * J.transpose();
      g += J * e;
    }
    Eigen::Matrix3d Hd = H;
    Hd.diagonal() *= 1.0 + lambda;
    const Eigen::Vector3d step = -Hd.ldlt().solve(g);
    if (!step.allFinite()) break;
    const double c = Cost(points, origins, x + step, gate_m);
    fit.iterations = it + 1;
    if (c < current) {
      x += step;
      current = c;
      lambda = std::max(1e-9, lambda * 0.3);
      if (step.norm() < 1e-8) break;
    } else if ((lambda *= 10.0) > 1e8) {
      break;
    }
  }
  if (!x.allFinite() || !(x.z() > 0.0)) return start;
  fit.center = x.head<2>();
  fit.radius_m = x.z();
  fit.rmse_m = std::sqrt(current / static_cast<double>(points.size()));
  fit.radius_sigma_m = RadiusSigma(points, origins, x, gate_m);
  return fit;
}

std::size_t RefineDbhAlongRays(TreeResult& result, const RayPoints& rays,
                               const DbhOptions& options) {
  constexpr double kGate = 0.1;  // m: residual gate, and the largest move accepted
  std::size_t refitted = 0;
  for (Tree& tree : result.trees) {
    if (!std::isfinite(tree.dbh_m) || !std::isfinite(tree.z_base_m)) continue;
    const double r0 = 0.5 * tree.dbh_m, z0 = tree.z_base_m + options.breast_height_m;
    std::vector<Eigen::Vector2d> p, s;
    for (std::size_t i = 0; i < rays.points.size(); ++i) {
      const Eigen::Vector3f& q = rays.points[i];
      if (std::abs(q.z() - z0) > options.band_m) continue;
      if ((q.head<2>().cast<double>() - tree.stem).norm() > r0 + kGate) continue;
      p.push_back(q.head<2>().cast<double>());
      s.push_back(rays.origins[i].head<2>().cast<double>());
    }
    if (p.size() < static_cast<std::size_t>(options.min_points)) continue;
    CircleFit start;
    start.center = tree.stem;
    start.radius_m = r0;
    start.converged = true;
    const CircleFit fit = RefineCircleAlongRays(p, s, start, kGate);
    // Not taken when the returns do not determine the diameter (rays from one side, the stem
    // thinner than the range noise): the refit then wanders along a flat valley of the cost.
    const bool determined = 2.0 * fit.radius_sigma_m <= options.max_dbh_sigma_m;
    if (!determined || (fit.center - tree.stem).norm() > kGate ||
        std::abs(fit.radius_m - r0) > kGate || 2.0 * fit.radius_m > options.max_dbh_m)
      continue;
    tree.stem = fit.center;
    tree.dbh_m = 2.0 * fit.radius_m;
    tree.dbh_rmse_m = fit.rmse_m;
    tree.dbh_points = p.size();
    ++refitted;
  }
  return refitted;
}

}  // namespace fieldslam::mappers::vegetation
