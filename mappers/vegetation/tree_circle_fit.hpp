#pragma once
/// Robust circle fit of a stem's cross-section (x-y of the points in a height band).
///
/// RANSAC over circles through 3 random points (inliers: |distance to centre - r| < inlier_m),
/// then the geometric fit on the best inlier set: minimise sum_i (||p_i - c|| - r)^2 over
/// (c_x, c_y, r) by Levenberg-Marquardt, started from the algebraic (Kasa) fit of the inliers
/// (least squares on x^2 + y^2 + D x + E y + F = 0); then the inliers are re-selected around the
/// refined circle at a robust scale of its residuals (max(inlier_m, 2.5 x 1.4826 x MAD)) and the
/// geometric fit repeated, up to 4 times (range noise comparable to the radius otherwise
/// leaves RANSAC's narrow annulus on a too small circle). The geometric fit is unbiased on a
/// partial arc where the algebraic one shrinks the circle (Chernov, "Circular and Linear
/// Regression", 2010, ch. 5), which matters for a stem seen from one side.

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

namespace fieldslam::mappers::vegetation {

/// A fitted circle with its diagnostics.
struct CircleFit {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< Centre, m.
  double radius_m = 0.0;                             ///< Radius, m.
  double rmse_m = 0.0;                               ///< RMS geometric residual of the inliers, m.
  /// Standard error of the radius, m (Gauss-Newton covariance s^2 (J^T J)^-1 at the solution;
  /// NaN when not determined).
  double radius_sigma_m = std::numeric_limits<double>::quiet_NaN();
  std::size_t inliers = 0;  ///< Points within the inlier distance.
  double arc_deg = 0.0;    ///< Arc covered by the inliers (360 minus the largest angular gap), deg.
  int iterations = 0;      ///< Levenberg-Marquardt iterations.
  bool converged = false;  ///< A circle was fitted (>= 3 non-collinear points, LM converged).
};

/// Options of FitCircle.
struct CircleFitOptions {
  double inlier_m = 0.04;       ///< RANSAC inlier distance, m.
  int ransac_iterations = 200;  ///< RANSAC draws.
  double max_radius_m = 0.75;   ///< Candidate circles larger than this are skipped, m.
  std::uint64_t seed = 1;       ///< Seed of the draws (the fit is deterministic).
};

/// The algebraic (Kasa) circle through `points` in the least-squares sense; converged = false
/// for fewer than 3 points or collinear ones.
CircleFit FitCircleAlgebraic(const std::vector<Eigen::Vector2d>& points);

/// Geometric least-squares refinement of `start` on `points` (Levenberg-Marquardt).
CircleFit RefineCircleGeometric(const std::vector<Eigen::Vector2d>& points, const CircleFit& start);

/// RANSAC + algebraic start + geometric refinement on the inliers (see the file comment).
CircleFit FitCircle(const std::vector<Eigen::Vector2d>& points, const CircleFitOptions& options);

}  // namespace fieldslam::mappers::vegetation
