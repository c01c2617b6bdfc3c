#include "mappers/vegetation/tree_rays.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <map>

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

/// The returns of one stem, each with the index (0..K-1) of the keyframe it came from; K = 0:
/// no per-keyframe offsets. `prior` weighs the offsets' squared norms against the squared
/// residuals.
struct RayProblem {
  const std::vector<Eigen::Vector2d>& p;
  const std::vector<Eigen::Vector2d>& s;
  std::vector<int> keyframe;
  int K = 0;
  double gate = 0.1, prior = 0.0;
};

/// The circle x = (cx, cy, r) and each keyframe's x-y offset (added to its returns and origin).
struct RayState {
  Eigen::Vector3d x;
  std::vector<Eigen::Vector2d> offset;
};

double Residual(const RayProblem& q, const RayState& st, std::size_t i) {
  if (q.K == 0) return AlongRay(q.p[i], q.s[i], st.x);
  const Eigen::Vector2d& o = st.offset[static_cast<std::size_t>(q.keyframe[i])];
  return AlongRay(q.p[i] + o, q.s[i] + o, st.x);
}

double Cost(const RayProblem& q, const RayState& st) {
  double c = 0.0;
  for (std::size_t i = 0; i < q.p.size(); ++i) {
    const double e = Residual(q, st, i);
    c += std::abs(e) < q.gate ? e * e : q.gate * q.gate;
  }
  for (const Eigen::Vector2d& o : st.offset) c += q.prior * o.squaredNorm();
  return c;
}

/// Gauss-Newton normal equations over the returns within the gate: circle block A, g_c; per
/// keyframe the coupling B_k, offset block D_k (with the prior) and g_k. An offset moves returns
/// and origin together, so d e / d o_k = -d e / d (cx, cy).
struct Normal {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g = Eigen::Vector3d::Zero();
  std::vector<Eigen::Matrix<double, 3, 2>> B;
  std::vector<Eigen::Matrix2d> D;
  std::vector<Eigen::Vector2d> gk;
  double sum2 = 0.0;
  std::size_t n = 0;
};

Normal Build(const RayProblem& q, const RayState& st) {
  Normal N;
  const auto K = static_cast<std::size_t>(q.K);
  N.B.assign(K, Eigen::Matrix<double, 3, 2>::Zero());
  N.D.assign(K, q.prior * Eigen::Matrix2d::Identity());
  N.gk.assign(K, Eigen::Vector2d::Zero());
  for (std::size_t k = 0; k < K; ++k) N.gk[k] = q.prior * st.offset[k];
  for (std::size_t i = 0; i < q.p.size(); ++i) {
    const double e = Residual(q, st, i);
    if (std::abs(e) >= q.gate) continue;
    const Eigen::Vector2d o =
        q.K == 0 ? Eigen::Vector2d::Zero() : st.offset[static_cast<std::size_t>(q.keyframe[i])];
    const Eigen::Vector3d J = Jacobian(q.p[i] + o, q.s[i] + o, st.x, e);
    N.A += J * J.transpose();
    N.g += J * e;
    N.sum2 += e * e;
    ++N.n;
    if (q.K == 0) continue;
    const auto k = static_cast<std::size_t>(q.keyframe[i]);
    const Eigen::Vector2d Jo = -J.head<2>();
    N.B[k] += J * Jo.transpose();
    N.D[k] += Jo * Jo.transpose();
    N.gk[k] += Jo * e;
  }
  return N;
}

/// The circle block with the offsets eliminated (Schur complement), damped by (1 + lambda) on
/// the diagonals; `rhs` = -(reduced gradient). The damped D_k^-1 are returned in `D_inv`.
Eigen::Matrix3d Reduced(const Normal& N, double lambda, Eigen::Vector3d* rhs,
                        std::vector<Eigen::Matrix2d>* D_inv) {
  Eigen::Matrix3d S = N.A;
  S.diagonal() *= 1.0 + lambda;
  *rhs = -N.g;
  D_inv->clear();
  for (std::size_t k = 0; k < N.D.size(); ++k) {
    Eigen::Matrix2d Dk = N.D[k];
    Dk.diagonal() *= 1.0 + lambda;
    D_inv->push_back(Dk.inverse());
    S -= N.B[k] * D_inv->back() * N.B[k].transpose();
    *rhs += N.B[k] * D_inv->back() * N.gk[k];
  }
  return S;
}

/// Standard error of the radius at `st`: s^2 (S^-1)_rr, S the undamped reduced normal matrix (the
/// radius' marginal), s^2 the mean squared residual within the gate (n - 3 degrees of freedom);
/// NaN when singular.
double RadiusSigma(const RayProblem& q, const RayState& st) {
  const Normal N = Build(q, st);
  Eigen::Vector3d rhs;
  std::vector<Eigen::Matrix2d> D_inv;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(Reduced(N, 0.0, &rhs, &D_inv));
  if (N.n <= 3 || lu.rank() < 3) return std::numeric_limits<double>::quiet_NaN();
  const double var = N.sum2 / static_cast<double>(N.n - 3) * lu.inverse()(2, 2);
  return var >= 0.0 ? std::sqrt(var) : std::numeric_limits<double>::quiet_NaN();
}

/// Levenberg-Marquardt from `st`; returns the final cost.
double Minimize(const RayProblem& q, RayState& st, int* iterations) {
  double lambda = 1e-3, current = Cost(q, st);
  for (int it = 0; it < 50; ++it) {
    const Normal N = Build(q, st);
    Eigen::Vector3d rhs;
    std::vector<Eigen::Matrix2d> D_inv;
    const Eigen::Vector3d dx = Reduced(N, lambda, &rhs, &D_inv).ldlt().solve(rhs);
    if (!dx.allFinite()) break;
    RayState next = st;
    next.x += dx;
    for (std::size_t k = 0; k < st.offset.size(); ++k)
      next.offset[k] -= D_inv[k] * (N.gk[k] + N.B[k].transpose() * dx);
    const double c = Cost(q, next);
    *iterations = it + 1;
    if (c < current) {
      st = std::move(next);
      current = c;
      lambda = std::max(1e-9, lambda * 0.3);
      if (dx.norm() < 1e-8) break;
    } else if ((lambda *= 10.0) > 1e8) {
      break;
    }
  }
  return current;
}

}  // namespace

CircleFit RefineCircleAlongRays(const std::vector<Eigen::Vector2d>& points,
                                const std::vector<Eigen::Vector2d>& origins, const CircleFit& start,
                                double gate_m, const std::vector<std::int64_t>& keyframes,
                                double keyframe_sigma_m) {
  CircleFit fit = start;
  if (points.size() < 3 || points.size() != origins.size() || !start.converged) return fit;
  RayProblem q{points, origins, {}, 0, gate_m, 0.0};
  RayState st{Eigen::Vector3d(start.center.x(), start.center.y(), start.radius_m), {}};
  if (keyframe_sigma_m > 0.0 && keyframes.size() == points.size()) {
    std::map<std::int64_t, int> index;  // keyframe id -> 0..K-1
    for (std::int64_t k : keyframes)
      q.keyframe.push_back(index.try_emplace(k, int(index.size())).first->second);
    q.K = static_cast<int>(index.size());
    st.offset.assign(index.size(), Eigen::Vector2d::Zero());
    // The offsets' prior against the residuals: noise variance (the start's mean squared
    // residual within the gate, at least 1 mm^2) over keyframe_sigma_m^2.
    const Normal N = Build(q, st);
    const double noise2 = N.n > 0 ? std::max(1e-6, N.sum2 / static_cast<double>(N.n)) : 1e-6;
    q.prior = noise2 / (keyframe_sigma_m * keyframe_sigma_m);
  }
  const double cost = Minimize(q, st, &fit.iterations);
  if (!st.x.allFinite() || !(st.x.z() > 0.0)) return start;
  fit.center = st.x.head<2>();
  fit.radius_m = st.x.z();
  fit.rmse_m = std::sqrt(cost / static_cast<double>(points.size()));
  fit.radius_sigma_m = RadiusSigma(q, st);
  return fit;
}

std::size_t RefineDbhAlongRays(TreeResult& result, const RayPoints& rays,
                               const DbhOptions& options) {
  constexpr double kGate = 0.1;  // m: residual gate, and the largest move accepted
  const bool per_keyframe = rays.keyframes.size() == rays.points.size();
  std::size_t refitted = 0;
  for (Tree& tree : result.trees) {
    if (!std::isfinite(tree.dbh_m) || !std::isfinite(tree.z_base_m)) continue;
    const double r0 = 0.5 * tree.dbh_m, z0 = tree.z_base_m + options.breast_height_m;
    std::vector<Eigen::Vector2d> p, s;
    std::vector<std::int64_t> keyframes;
    for (std::size_t i = 0; i < rays.points.size(); ++i) {
      const Eigen::Vector3f& q = rays.points[i];
      if (std::abs(q.z() - z0) > options.band_m) continue;
      if ((q.head<2>().cast<double>() - tree.stem).norm() > r0 + kGate) continue;
      p.push_back(q.head<2>().cast<double>());
      s.push_back(rays.origins[i].head<2>().cast<double>());
      if (per_keyframe) keyframes.push_back(rays.keyframes[i]);
    }
    if (p.size() < static_cast<std::size_t>(options.min_points)) continue;
    CircleFit start;
    start.center = tree.stem;
    start.radius_m = r0;
    start.converged = true;
    const CircleFit fit =
        RefineCircleAlongRays(p, s, start, kGate, keyframes, options.keyframe_sigma_m);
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
