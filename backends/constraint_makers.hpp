#pragma once
/// The one constraint path: what frontends hand the graph (core::GraphConstraint) waits in a
/// ConstraintQueue until the estimator attaches it at a keyframe; a table of factor makers, one
/// per kind, turns each into factors of the window (graph_state.hpp's active subset) and of the
/// archive every global solve reads.
///
/// A new kind of measurement is one value type in core/graph_constraints.hpp (an alternative of
/// GraphConstraint) and one FactorMaker specialization here: the queue instantiates the maker
/// of every alternative, so a kind without one does not compile.

#include <cstddef>
#include <tuple>
#include <variant>
#include <vector>

#include "backends/backend_options.hpp"
#include "backends/factor_builder.hpp"
#include "backends/graph_state.hpp"
#include "backends/sliding_window.hpp"
#include "core/counters.hpp"
#include "core/graph_constraints.hpp"
#include "core/logger.hpp"

namespace fieldslam::backends {

/// When the makers run.
enum class AttachPhase {
  kKeyframe,  ///< At a new keyframe: into the window (where its keyframes are) and the archive.
  kFinal,     ///< The data ended: relative poses into the archive only, GNSS positions bracketed
              ///< with extrapolation beyond the newest keyframe.
  kArchive,   ///< After a global solve: relative poses into the archive only; the rest waits.
};

/// What a maker works with.
struct MakerContext {
  GraphState& graph;
  SlidingWindow& window;
  LandmarkBook& landmarks;
  const EstimatorOptions& estimator_options;
  const WindowOptions& options;
  core::Counters& counts;
  core::Logger& log;
  AttachPhase phase = AttachPhase::kKeyframe;
  std::size_t archived = 0;  ///< Factors the makers added to the archive in this pass.
  /// Of them, the loop closures: the newer keyframe of each.
  std::vector<std::int64_t> loop_ends = {};
};

/// The maker of one kind: consumes from `pending` what it can attach now and leaves what must
/// wait (a GNSS position beyond the newest keyframe).
template <class Constraint>
struct FactorMaker;

template <>
struct FactorMaker<core::RelativePoseConstraint> {
  static void Make(std::vector<core::RelativePoseConstraint>& pending, MakerContext& ctx);
};
template <>
struct FactorMaker<core::LoopWithdrawal> {
  static void Make(std::vector<core::LoopWithdrawal>& pending, MakerContext& ctx);
};
template <>
struct FactorMaker<core::MapPoseConstraint> {
  static void Make(std::vector<core::MapPoseConstraint>& pending, MakerContext& ctx);
};
template <>
struct FactorMaker<core::ImuConstraint> {
  static void Make(std::vector<core::ImuConstraint>& pending, MakerContext& ctx);
};
template <>
struct FactorMaker<core::StereoCameraModel> {
  static void Make(std::vector<core::StereoCameraModel>& pending, MakerContext& ctx);
};
template <>
struct FactorMaker<core::StereoLandmarkObservation> {
  static void Make(std::vector<core::StereoLandmarkObservation>& pending, MakerContext& ctx);
};
template <>
struct FactorMaker<core::PositionConstraint> {
  static void Make(std::vector<core::PositionConstraint>& pending, MakerContext& ctx);
};

/// The keyframes around `tau` among `keyframes` (id, stamp; time order); extrapolates from the
/// last two beyond the newest when `extrapolate`; a fix within 1 us of a keyframe sits on it
/// when `allow_at_pose`. nullopt when `tau` precedes the first keyframe or cannot be placed.
std::optional<PositionBracket> BracketPosition(
    const std::vector<std::pair<std::int64_t, core::Timestamp>>& keyframes, core::Timestamp tau,
    bool extrapolate, bool allow_at_pose);

/// The constraints handed since the last attachment, one queue per kind.
class ConstraintQueue {
 public:
  /// Queues a constraint of any kind.
  void Push(const core::GraphConstraint& c) {
    if (CancelsAPendingOpposite(c)) return;
    std::visit([this](const auto& v) { QueueOf<std::decay_t<decltype(v)>>().push_back(v); }, c);
  }
  /// Runs every kind's maker, in the order of GraphConstraint's alternatives.
  void AttachAll(MakerContext& ctx) {
    std::apply([&ctx](auto&... queue) { (MakeAll(queue, ctx), ...); }, queues_);
  }

 private:
  // A loop closure and a withdrawal of the same loop (stamps, source) waiting for the same
  // keyframe cancel each other: they came in that order, but the makers run kind by kind.
  bool CancelsAPendingOpposite(const core::GraphConstraint& c);
  template <class Variant>
  struct Queues;
  template <class... Kinds>
  struct Queues<std::variant<Kinds...>> {
    using type = std::tuple<std::vector<Kinds>...>;
  };
  template <class Kind>
  std::vector<Kind>& QueueOf() {
    return std::get<std::vector<Kind>>(queues_);
  }
  template <class Kind>
  static void MakeAll(std::vector<Kind>& queue, MakerContext& ctx) {
    FactorMaker<Kind>::Make(queue, ctx);
  }

  Queues<core::GraphConstraint>::type queues_;
};

}  // namespace fieldslam::backends
