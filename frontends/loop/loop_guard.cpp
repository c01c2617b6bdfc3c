#include "frontends/loop/loop_guard.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/units.hpp"

namespace fieldslam::frontends::loop {

void LoopGuardOptions::Visit(core::ConfigVisitor& v) {
  v.Section("pcm", pcm, "pairwise consistency of the held loops (pcm.hpp)");
  v.Field("translation_drift", translation_drift,
          core::Spec("", "translation sigma of the estimate between two keyframes per metre apart")
              .Min(1e-4));
  v.Field("rotation_drift_deg_per_m", rotation_drift_deg_per_m,
          core::Spec("deg/m", "rotation sigma of the estimate between two keyframes per metre")
              .Min(0.0));
  v.Field("min_sigma_m", min_sigma_m,
          core::Spec("m", "translation sigma of the estimate at least").Min(1e-3));
  v.Field("min_sigma_deg", min_sigma_deg,
          core::Spec("deg", "rotation sigma of the estimate at least").Min(1e-3));
}

LoopGuard::LoopGuard(const LoopGuardOptions& options) : options_(options) {}

namespace {

// The covariance of a relative-pose measurement from its information (pseudo-inverse along
// the directions it constrains; a large variance along the others).
core::Matrix6d CovarianceOf(const core::Matrix6d& information) {
  const Eigen::SelfAdjointEigenSolver<core::Matrix6d> es(0.5 *
                                                         (information + information.transpose()));
  Eigen::Matrix<double, 6, 1> d = es.eigenvalues();
  const double top = std::max(d.maxCoeff(), 1e-12);
  for (int i = 0; i < 6; ++i) d(i) = d(i) > 1e-9 * top ? 1.0 / d(i) : 1e6;
  return es.eigenvectors() * d.asDiagonal() * es.eigenvectors().transpose();
}

}  // namespace

std::vector<core::RelativePoseConstraint> LoopGuard::Offer(const core::RelativePoseConstraint& loop,
                                                           const EstimatorContext& ctx) {
  loops_.push_back(loop);
  const LoopGuardOptions o = options_;
  const RelativePoseOf estimate = [&ctx, o](std::int64_t a,
                                            std::int64_t b) -> std::optional<RelativePoseEstimate> {
    const auto sa = ctx.PredictState(a);
    const auto sb = ctx.PredictState(b);
    if (!sa || !sb) return std::nullopt;
    RelativePoseEstimate e;
    e.T_a_b = sa->T_world_body.Inverse() * sb->T_world_body;
    const double d = e.T_a_b.translation.norm();
    const double st = std::max(o.min_sigma_m, o.translation_drift * d);
    const double sr = core::DegToRad(std::max(o.min_sigma_deg, o.rotation_drift_deg_per_m * d));
    e.covariance.diagonal() << Eigen::Vector3d::Constant(st * st),
        Eigen::Vector3d::Constant(sr * sr);
    return e;
  };
  // The candidates are rebuilt with the current estimates: they move as the graph does.
  std::vector<LoopCandidate> candidates;
  candidates.reserve(loops_.size());
  for (const auto& c : loops_) {
    LoopCandidate k;
    k.from_id = c.from_ns;
    k.to_id = c.to_ns;
    k.T_from_to = c.T_from_to;
    k.covariance = CovarianceOf(c.information);
    candidates.push_back(k);
  }
  const PcmUpdate update = SelectConsistentLoops(candidates, estimate, options_.pcm);
  std::vector<core::RelativePoseConstraint> out;
  std::set<std::size_t> accepted(update.accepted.begin(), update.accepted.end());
  for (std::size_t i : accepted)
    if (handed_.insert(i).second) out.push_back(loops_[i]);
  withdrawn_later_ = static_cast<std::size_t>(std::count_if(
      handed_.begin(), handed_.end(), [&](std::size_t i) { return !accepted.count(i); }));
  return out;
}

}  // namespace fieldslam::frontends::loop
