#pragma once
/// The false-positive guard of loop closures from place recognition: a verified closure is held
/// until it is pairwise consistent (pcm.hpp) with others and the estimate between them, and
/// handed to the graph only as a member of the largest consistent set. Robust losses bound what
/// one wrong loop does to the map; this guard keeps it out of the graph.
///
/// The relative pose between two keyframes for the consistency test comes from the estimator's
/// current estimates (EstimatorContext::PredictState); its covariance is a drift model: a
/// translation sigma of `translation_drift` times the distance between the keyframes (at least
/// `min_sigma_m`), a rotation sigma of `rotation_drift_deg_per_m` times the distance (at least
/// `min_sigma_deg`), per axis. Loops are keyed by their keyframe stamps.
///
/// Before that, a loop must be plausible against the estimate itself: along the directions it
/// measures (non-zero information), the motion it claims may differ from the estimate's by at
/// most the drift the path between the two keyframes can have
/// built up (`max_drift_fraction` of that path, at least `min_drift_m`; `max_drift_deg_per_m`,
/// at least `min_drift_deg`). Where the scene repeats (a canal's banks, rows of trees), wrong
/// matches far along it agree with each other, so pairwise consistency alone cannot reject
/// them; the drift bound does. The path comes from NoteKeyframe (the caller's keyframes with
/// their estimated positions).
///
/// PCM runs over the newest `max_candidates` plausible loops only: its maximum clique is
/// exponential in the worst case, and a revisit is checked against the loops around it.
///
/// A handed loop that a later consistent set leaves out is taken back: TakeWithdrawn returns it
/// for the caller to hand the graph a core::LoopWithdrawal (it leaves the global graph and the
/// final batch); should it become consistent again, it is handed again.

#include <map>
#include <set>
#include <vector>

#include "core/config.hpp"
#include "core/graph_constraints.hpp"
#include "frontends/api/frontend.hpp"
#include "frontends/loop/pcm.hpp"

namespace fieldslam::frontends::loop {

/// Options of LoopGuard (YAML `...place_recognition.guard:`).
struct LoopGuardOptions {
  PcmOptions pcm;                          ///< Pairwise consistency.
  double translation_drift = 0.05;         ///< Estimate's translation sigma per metre apart, 1.
  double rotation_drift_deg_per_m = 0.05;  ///< Its rotation sigma per metre apart, deg/m.
  double min_sigma_m = 0.2;                ///< Translation sigma at least, m.
  double min_sigma_deg = 1.0;              ///< Rotation sigma at least, deg.
  double max_drift_fraction = 0.03;        ///< A loop may correct the estimate by this per metre.
  double min_drift_m = 1.0;                ///< And by this much at least, m.
  double max_drift_deg_per_m = 0.05;       ///< Its rotation by this per metre, deg/m.
  double min_drift_deg = 3.0;              ///< And by this much at least, deg.
  int max_candidates = 40;                 ///< PCM looks at the newest this many loops.

  void Visit(core::ConfigVisitor& v);
};

/// Held loops and the consistent ones handed out.
class LoopGuard {
 public:
  explicit LoopGuard(const LoopGuardOptions& options = {});
  /// Offers a verified loop; returns the loops to hand to the graph now (this one and earlier
  /// held ones that its arrival made consistent), in the order they were offered.
  std::vector<core::RelativePoseConstraint> Offer(const core::RelativePoseConstraint& loop,
                                                  const EstimatorContext& ctx);
  /// Notes a keyframe and its estimated position (time order), for the path between loops.
  void NoteKeyframe(core::Timestamp stamp, const Eigen::Vector3d& p_world);
  /// How far a loop between two noted keyframes may move the estimate's relative translation:
  /// max(min_drift_m, max_drift_fraction * the path between them), m.
  double MaxDriftM(core::Timestamp a, core::Timestamp b) const;
  /// Loops offered (implausible ones included), rejected as implausible against the estimate,
  /// handed out (and not taken back), and taken back (withdrawals, counted each time).
  std::size_t offered() const { return loops_.size() + implausible_; }
  std::size_t implausible() const { return implausible_; }
  std::size_t handed() const { return handed_.size(); }
  std::size_t withdrawn_later() const { return withdrawn_later_; }
  /// The handed loops taken back since the last call (each once), in the order found.
  std::vector<core::LoopWithdrawal> TakeWithdrawn();

 private:
  double PathBetween(core::Timestamp a, core::Timestamp b) const;

  LoopGuardOptions options_;
  std::vector<core::RelativePoseConstraint> loops_;  // by PCM index
  std::set<std::size_t> handed_;
  std::size_t withdrawn_later_ = 0;
  std::vector<core::RelativePoseConstraint> withdrawn_;  // not taken yet
  std::size_t implausible_ = 0;
  std::map<core::Timestamp, double> path_m_;  // path length from the first noted keyframe
  std::optional<Eigen::Vector3d> last_position_;
};

}  // namespace fieldslam::frontends::loop
