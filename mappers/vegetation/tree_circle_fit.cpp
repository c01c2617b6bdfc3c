#include "mappers/vegetation/tree_circle_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace fieldslam::mappers::vegetation {
namespace {

/// Circle through three points; false when they are (nearly) collinear.
bool CircleThrough(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c,
                   Eigen::Vector2d* center, double* radius) {
  const Eigen::Vector2d ab = b - a, ac = c - a;
  const double d = 2.0 * (ab.x() * ac.y() - ab.y() * ac.x());
  if (std::abs(d) < 1e-12) return false;
  const double ab2 = ab.squaredNorm(), ac2 = ac.squaredNorm();
  const Eigen::Vector2d u((ac.y() * ab2 - ab.y() * ac2) / d, (ab.x() * ac2 - ac.x() * ab2) / d);
  *center = a + u;
  *radius = u.norm();
  return true;
}

double ArcDegrees(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector2d& center) {
  if (points.size() < 2) return 0.0;
  std::vector<double> angles;
  angles.reserve(points.size());
  for (const auto& p : points) angles.push_back(std::atan2(p.y() - center.y(), p.x() - center.x()));
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2.0 * M_PI - angles.back();
  for (std::size_t i = 1; i < angles.size(); ++i) gap = std::max(gap, angles[i] - angles[i - 1]);
  return (2.0 * M_PI - gap) * 180.0 / M_PI;
}

std::vector<Eigen::Vector2d> Inliers(const std::vector<Eigen::Vector2d>& points,
                                     const Eigen::Vector2d& center, double radius, double tol) {
  std::vector<Eigen::Vector2d> in;
  for (const auto& p : points)
    if (std::abs((p - center).norm() - radius) < tol) in.push_back(p);
  return in;
}

/// Re-selects the inliers around `fit` at a robust scale of its residuals (2.5 x 1.4826 x MAD,
/// at least `min_tol`) and refits, up to 4 times: a RANSAC annulus as wide as the noise favours
/// small circles when the noise is not small against the radius.
CircleFit RobustRefit(const std::vector<Eigen::Vector2d>& points, CircleFit fit, double min_tol) {
  for (int pass = 0; pass < 4 && fit.converged; ++pass) {
    std::vector<double> res;
    res.reserve(points.size());
    for (const auto& p : points) res.push_back(std::abs((p - fit.center).norm() - fit.radius_m));
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(),
                     sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double tol = std::max(min_tol, 2.5 * 1.4826 * sorted[sorted.size() / 2]);
    std::vector<Eigen::Vector2d> next;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (res[i] < tol) next.push_back(points[i]);
    if (next.size() < 3) break;
    const bool same = next.size() == fit.inliers;
    fit = RefineCircleGeometric(next, fit);
    if (same) break;
  }
  return fit;
}

/// Standard error of the radius of the geometric fit x = (cx, cy, r): s^2 (J^T J)^-1, s^2 the
/// mean squared residual over n - 3 degrees of freedom; NaN when not determined.
double GeometricRadiusSigma(const std::vector<Eigen::Vector2d>& points, const Eigen::Vector3d& x,
                            double cost) {
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (const auto& p : points) {
    const Eigen::Vector2d d = p - x.head<2>();
    const double n = std::max(d.norm(), 1e-12);
    const Eigen::Vector3d J(-d.x() / n, -d.y() / n, -1.0);
    H += J * J.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(H);
  if (points.size() <= 3 || lu.rank() < 3) return std::numeric_limits<double>::quiet_NaN();
  const double var = cost / static_cast<double>(points.size() - 3) * lu.inverse()(2, 2);
  return var >= 0.0 ? std::sqrt(var) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace

CircleFit FitCircleAlgebraic(const std::vector<Eigen::Vector2d>& points) {
  CircleFit fit;
  if (points.size() < 3) return fit;
  // Centre the points for conditioning.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::MatrixXd A(points.size(), 3);
  Eigen::VectorXd b(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d q = points[i] - mean;
    A.row(static_cast<Eigen::Index>(i)) << q.x(), q.y(), 1.0;
    b(static_cast<Eigen::Index>(i)) = -q.squaredNorm();
  }
  const Eigen::Matrix3d AtA = A.transpose() * A;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(AtA);
  if (lu.rank() < 3) return fit;
  const Eigen::Vector3d x = lu.solve(A.transpose() * b);
  const Eigen::Vector2d c(-0.5 * x(0), -0.5 * x(1));
  const double r2 = c.squaredNorm() - x(2);
  if (!(r2 > 0.0) || !std::isfinite(r2)) return fit;
  fit.center = c + mean;
  fit.radius_m = std::sqrt(r2);
  fit.inliers = points.size();
  fit.converged = true;
  return fit;
}

CircleFit RefineCircleGeometric(const std::vector<Eigen::Vector2d>& points,
                                const CircleFit& start) {
  CircleFit fit = start;
  if (points.size() < 3 || !start.converged) return fit;
  Eigen::Vector3d x(start.center.x(), start.center.y(), start.radius_m);
  const auto cost = [&points](const Eigen::Vector3d& s) {
    double c = 0.0;
    for (const auto& p : points) {
      const double e = (p - s.head<2>()).norm() - s.z();
      c += e * e;
    }
    return c;
  };
  double lambda = 1e-3, current = cost(x);
  fit.converged = false;
  for (int it = 0; it < 50; ++it) {
    fit.iterations = it + 1;
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (const auto& p : points) {
      const Eigen::Vector2d d = p - x.head<2>();
      const double n = std::max(d.norm(), 1e-12);
      const Eigen::Vector3d J(-d.x() / n, -d.y() / n, -1.0);  // d residual / d (cx, cy, r)
      const double e = n - x.z();
      H += J * J.transpose();
      g += J * e;
    }
    Eigen::Matrix3d Hd = H;
    Hd.diagonal() *= 1.0 + lambda;
    const Eigen::Vector3d step = -Hd.ldlt().solve(g);
    if (!step.allFinite()) break;
    const Eigen::Vector3d next = x + step;
    const double c = cost(next);
    if (c < current) {
      const bool small = step.norm() < 1e-9 || current - c < 1e-14 * (1.0 + current);
      x = next;
      current = c;
      lambda = std::max(1e-9, lambda * 0.3);
      if (small) {
        fit.converged = true;
        break;
      }
    } else {
      lambda *= 10.0;
      if (lambda > 1e8) {
        fit.converged = true;  // no descent left: at the minimum up to round-off
        break;
      }
    }
  }
  if (!(x.z() > 0.0) || !x.allFinite()) {
    fit.converged = false;
    return fit;
  }
  fit.center = x.head<2>();
  fit.radius_m = x.z();
  fit.rmse_m = std::sqrt(current / static_cast<double>(points.size()));
  fit.radius_sigma_m = GeometricRadiusSigma(points, x, current);
  fit.inliers = points.size();
  fit.arc_deg = ArcDegrees(points, fit.center);
  return fit;
}

CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points, const CircleFitOptions& options) {
  CircleFit best;
  if (points.size() < 3) return best;
  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<std::size_t> pick(0, points.size() - 1);
  std::size_t best_count = 0;
  Eigen::Vector2d best_c = Eigen::Vector2d::Zero();
  double best_r = 0.0;
  for (int it = 0; it < options.ransac_iterations; ++it) {
    const std::size_t i = pick(rng), j = pick(rng), k = pick(rng);
    if (i == j || j == k || i == k) continue;
    Eigen::Vector2d c;
    double r = 0.0;
    if (!CircleThrough(points[i], points[j], points[k], &c, &r) || r > options.max_radius_m)
      continue;
    std::size_t count = 0;
    for (const auto& p : points) count += std::abs((p - c).norm() - r) < options.inlier_m;
    if (count > best_count) {
      best_count = count;
      best_c = c;
      best_r = r;
    }
  }
  if (best_count < 3) return best;
  std::vector<Eigen::Vector2d> in = Inliers(points, best_c, best_r, options.inlier_m);
  CircleFit start = FitCircleAlgebraic(in);
  if (!start.converged || start.radius_m > 2.0 * options.max_radius_m) {
    start.center = best_c;
    start.radius_m = best_r;
    start.converged = true;
  }
  CircleFit fit = RefineCircleGeometric(in, start);
  fit = RobustRefit(points, fit, options.inlier_m);
  if (fit.converged && fit.radius_m > options.max_radius_m) fit.converged = false;
  return fit;
}

}  // namespace fieldslam::mappers::vegetation
