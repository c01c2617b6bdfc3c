#include "frontends/loop/loop_guard.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iterator>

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
  v.Field("max_drift_fraction", max_drift_fraction,
          core::Spec("",
                     "a loop may move the estimate's relative pose by this fraction of the path "
                     "between its keyframes at most (look-alike places farther off are rejected)")
              .Min(0.0));
  v.Field("min_drift_m", min_drift_m,
          core::Spec("m", "and by this much at least, however short the path").Min(0.0));
  v.Field("max_drift_deg_per_m", max_drift_deg_per_m,
          core::Spec("deg/m", "a loop may rotate the estimate's relative pose by this per metre")
              .Min(0.0));
  v.Field("min_drift_deg", min_drift_deg, core::Spec("deg", "and by this much at least").Min(0.0));
}

void LoopGuard::NoteKeyframe(core::Timestamp stamp, const Eigen::Vector3d& p_world) {
  if (!p_world.allFinite() || (!path_m_.empty() && stamp <= path_m_.rbegin()->first)) return;
  const double before = path_m_.empty() ? 0.0 : path_m_.rbegin()->second;
  path_m_[stamp] = before + (last_position_ ? (p_world - *last_position_).norm() : 0.0);
  last_position_ = p_world;
}

LoopGuard::LoopGuard(const LoopGuardOptions& options) : options_(options) {}

double LoopGuard::PathBetween(core::Timestamp a, core::Timestamp b) const {
  const auto path_at = [this](core::Timestamp t) {
    auto it = path_m_.upper_bound(t);
    return it == path_m_.begin() ? 0.0 : std::prev(it)->second;
  };
  return std::abs(path_at(b) - path_at(a));
}

double LoopGuard::MaxDriftM(core::Timestamp a, core::Timestamp b) const {
  return std::max(options_.min_drift_m, options_.max_drift_fraction * PathBetween(a, b));
}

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
  // Plausible against the estimate: within the drift the path between them allows.
  const auto from = ctx.PredictState(loop.from_ns);
  const auto to = ctx.PredictState(loop.to_ns);
  if (!from || !to) {
    ++implausible_;
    return {};
  }
  const double path = PathBetween(loop.from_ns, loop.to_ns);
  // Only along the directions the loop measures: where its information is zero (a canal's
  // axis) its motion is the registration's starting guess, not a claim.
  const core::SE3 T_est = from->T_world_body.Inverse() * to->T_world_body;
  Eigen::Matrix<double, 6, 1> e;
  e.head<3>() = loop.T_from_to.translation - T_est.translation;
  const Eigen::AngleAxisd turn(T_est.rotation.conjugate() * loop.T_from_to.rotation);
  e.tail<3>() = turn.angle() * turn.axis();
  const Eigen::SelfAdjointEigenSolver<core::Matrix6d> es(
      0.5 * (loop.information + loop.information.transpose()));
  const double top = std::max(es.eigenvalues().maxCoeff(), 1e-12);
  Eigen::Matrix<double, 6, 1> measured = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i = 0; i < 6; ++i)
    if (es.eigenvalues()(i) > 1e-6 * top)
      measured += es.eigenvectors().col(i) * es.eigenvectors().col(i).dot(e);
  const double angle_deg = core::RadToDeg(measured.tail<3>().norm());
  if (measured.head<3>().norm() >
          std::max(options_.min_drift_m, options_.max_drift_fraction * path) ||
      angle_deg > std::max(options_.min_drift_deg, options_.max_drift_deg_per_m * path)) {
    ++implausible_;
    return {};
  }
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
  const std::size_t first = loops_.size() > static_cast<std::size_t>(options_.max_candidates)
                                ? loops_.size() - static_cast<std::size_t>(options_.max_candidates)
                                : 0;
  std::vector<LoopCandidate> candidates;
  candidates.reserve(loops_.size() - first);
  for (std::size_t i = first; i < loops_.size(); ++i) {
    const auto& c = loops_[i];
    LoopCandidate k;
    k.from_id = c.from_ns;
    k.to_id = c.to_ns;
    k.T_from_to = c.T_from_to;
    k.covariance = CovarianceOf(c.information);
    candidates.push_back(k);
  }
  const PcmUpdate update = SelectConsistentLoops(candidates, estimate, options_.pcm);
  std::vector<core::RelativePoseConstraint> out;
  std::set<std::size_t> accepted;  // indices into loops_
  for (std::size_t i : update.accepted) accepted.insert(first + i);
  for (std::size_t i : accepted)
    if (handed_.insert(i).second) out.push_back(loops_[i]);
  // Among the loops PCM looked at: handed earlier, outside the consistent set now. They are
  // taken back (TakeWithdrawn); should they become consistent again, they are handed again.
  for (auto it = handed_.lower_bound(first); it != handed_.end();) {
    if (accepted.count(*it)) {
      ++it;
      continue;
    }
    withdrawn_.push_back(loops_[*it]);
    ++withdrawn_later_;
    it = handed_.erase(it);
  }
  return out;
}

std::vector<core::LoopWithdrawal> LoopGuard::TakeWithdrawn() {
  std::vector<core::LoopWithdrawal> out;
  out.reserve(withdrawn_.size());
  for (const auto& c : withdrawn_) out.push_back({c.from_ns, c.to_ns, c.source});
  withdrawn_.clear();
  return out;
}

}  // namespace fieldslam::frontends::loop
