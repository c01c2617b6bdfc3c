#include "backends/constraint_makers.hpp"

#include <algorithm>
#include <cstdlib>
#include <iterator>
#include <set>

#include "core/strings.hpp"

namespace fieldslam::backends {

namespace {

bool Finite(const core::RelativePoseConstraint& c) {
  return c.T_from_to.translation.allFinite() && c.information.allFinite();
}

std::string Span(const core::RelativePoseConstraint& c) {
  return c.source + " relative pose " + core::FormatSeconds(c.from_ns) + " -> " +
         core::FormatSeconds(c.to_ns) + " s";
}

// A relative pose into the window: between two of its keyframes, or anchored at the estimate
// of an earlier keyframe that left it (a loop closure).
void AttachRelativeToWindow(const core::RelativePoseConstraint& c, std::int64_t a, std::int64_t b,
                            const WindowFactor& f, MakerContext& ctx) {
  if (ctx.window.Contains(a) && ctx.window.Contains(b)) {
    ctx.window.AddFactor(f);
  } else if (ctx.window.Contains(b)) {
    WindowFactor anchored =
        MakeAnchoredRelativePoseFactor(c, ctx.graph.Keyframe(a).state.T_world_body, b);
    anchored.loss = f.loss;
    if (c.loop_closure) ctx.graph.NoteLoopFactor(a, b, c.source, anchored);
    ctx.window.AddFactor(std::move(anchored));
    ctx.counts.Add("anchored_relative_poses");
  } else {
    // Both ends left the window (a closure handed out late): only the global solves have it.
    ctx.counts.Add("relative_poses_batch_only");
    ctx.log.Debug("estimator: " + Span(c) +
                  ": both keyframes left the window; kept for the final batch only");
  }
}

}  // namespace

void FactorMaker<core::RelativePoseConstraint>::Make(
    std::vector<core::RelativePoseConstraint>& pending, MakerContext& ctx) {
  const bool online = ctx.phase == AttachPhase::kKeyframe;
  for (const auto& c : pending) {
    const auto a = ctx.graph.IdAt(c.from_ns);
    const auto b = ctx.graph.IdAt(c.to_ns);
    if (!a || !b || *a == *b || !Finite(c)) {
      ctx.counts.Add("dropped_constraints");
      if (online)
        ctx.log.Warn("estimator: " + Span(c) + " dropped: not between two keyframes or not finite");
      continue;
    }
    WindowFactor f = MakeRelativePoseFactor(c, *a, *b);
    f.loss = c.loop_closure ? LoopLossOf(ctx.options) : OdometryLossOf(ctx.options);
    f.loop_closure = c.loop_closure;
    ctx.graph.Archive(f);
    ctx.archived += 1;
    if (c.loop_closure) {
      ctx.loop_ends.push_back(std::max(*a, *b));
      ctx.graph.NoteLoopFactor(*a, *b, c.source, f);
    }
    // A loop to a keyframe that left the window is an edge of the online pose graph; one
    // inside the window reaches it through the summary edges.
    if (online && c.loop_closure && !(ctx.window.Contains(*a) && ctx.window.Contains(*b)))
      ctx.graph.AddPoseGraphFactor(f);
    if (online) AttachRelativeToWindow(c, *a, *b, f, ctx);
  }
  pending.clear();
}

void FactorMaker<core::MapPoseConstraint>::Make(std::vector<core::MapPoseConstraint>& pending,
                                                MakerContext& ctx) {
  const bool online = ctx.phase == AttachPhase::kKeyframe;
  for (const auto& c : pending) {
    const auto id = ctx.graph.IdAt(c.stamp_ns);
    if (!id || !c.T_world_body.translation.allFinite() ||
        !c.T_world_body.rotation.coeffs().allFinite() || !c.information.allFinite()) {
      ctx.counts.Add("dropped_constraints");
      if (online)
        ctx.log.Warn("estimator: " + c.source +
                     " map pose at t=" + core::FormatSeconds(c.stamp_ns) +
                     " s dropped: not at a keyframe or not finite");
      continue;
    }
    WindowFactor f = MakePosePrior(*id, c.T_world_body, c.information);
    f.source = c.source;
    ctx.graph.Archive(f);
    ctx.archived += 1;
    ctx.counts.Add("map_poses");
    // The map holds the world frame: every solve of the pose graph keeps it.
    if (online) ctx.graph.AddPoseGraphFactor(f);
    if (online && ctx.window.Contains(*id)) ctx.window.AddFactor(std::move(f));
  }
  pending.clear();
}

bool ConstraintQueue::CancelsAPendingOpposite(const core::GraphConstraint& c) {
  const auto same = [](const core::RelativePoseConstraint& r, const core::LoopWithdrawal& w) {
    return r.loop_closure && r.from_ns == w.from_ns && r.to_ns == w.to_ns && r.source == w.source;
  };
  auto& loops = QueueOf<core::RelativePoseConstraint>();
  auto& withdrawals = QueueOf<core::LoopWithdrawal>();
  if (const auto* w = std::get_if<core::LoopWithdrawal>(&c)) {
    const auto it =
        std::find_if(loops.begin(), loops.end(),
                     [&](const core::RelativePoseConstraint& r) { return same(r, *w); });
    if (it == loops.end()) return false;
    loops.erase(it);
    return true;
  }
  if (const auto* r = std::get_if<core::RelativePoseConstraint>(&c)) {
    const auto it = std::find_if(withdrawals.begin(), withdrawals.end(),
                                 [&](const core::LoopWithdrawal& w) { return same(*r, w); });
    if (it == withdrawals.end()) return false;
    withdrawals.erase(it);
    return true;
  }
  return false;
}

void FactorMaker<core::LoopWithdrawal>::Make(std::vector<core::LoopWithdrawal>& pending,
                                             MakerContext& ctx) {
  for (const auto& w : pending) {
    const auto a = ctx.graph.IdAt(w.from_ns);
    const auto b = ctx.graph.IdAt(w.to_ns);
    std::vector<std::shared_ptr<ceres::CostFunction>> costs;
    if (a && b) costs = ctx.graph.WithdrawLoop(*a, *b, w.source);
    if (costs.empty()) {
      ctx.counts.Add("loop_withdrawals_unknown");
      continue;
    }
    ctx.counts.Add("loops_withdrawn");
    // Once its keyframe left the window, the loop's window factor is in the marginalization
    // prior: that trace stays.
    if (ctx.window.RemoveFactors(costs) == 0 && !ctx.window.Contains(*b))
      ctx.counts.Add("loops_withdrawn_outside_the_window");
    ctx.loop_ends.push_back(std::max(*a, *b));  // the global graph solves without it
    ctx.log.Debug("estimator: " + w.source + " loop " + core::FormatSeconds(w.from_ns) + " -> " +
                  core::FormatSeconds(w.to_ns) + " s withdrawn");
  }
  pending.clear();
}

void FactorMaker<core::ImuConstraint>::Make(std::vector<core::ImuConstraint>& pending,
                                            MakerContext& ctx) {
  if (ctx.phase == AttachPhase::kArchive) return;
  // An interval handed after the last keyframe has no keyframe to end at.
  if (ctx.phase == AttachPhase::kKeyframe) {
    for (const auto& c : pending) {
      const auto a = ctx.graph.IdAt(c.preintegrated.start_ns);
      const auto b = ctx.graph.IdAt(c.preintegrated.end_ns);
      if (!a || !b || c.preintegrated.dt_s <= 0.0) {
        ctx.counts.Add("dropped_constraints");
        continue;
      }
      WindowFactor f = MakeImuFactor(c, *a, *b);
      ctx.graph.Archive(f);
      ctx.archived += 1;
      if (ctx.window.Contains(*a) && ctx.window.Contains(*b)) ctx.window.AddFactor(std::move(f));
    }
  }
  pending.clear();
}

void FactorMaker<core::StereoCameraModel>::Make(std::vector<core::StereoCameraModel>& pending,
                                                MakerContext& ctx) {
  for (const auto& camera : pending) ctx.landmarks.SetCamera(camera);
  pending.clear();
}

void FactorMaker<core::StereoLandmarkObservation>::Make(
    std::vector<core::StereoLandmarkObservation>& pending, MakerContext& ctx) {
  if (ctx.phase == AttachPhase::kArchive) return;
  if (ctx.phase == AttachPhase::kKeyframe) {
    const auto id_at = [&ctx](core::Timestamp t) { return ctx.graph.IdAt(t); };
    ctx.landmarks.Attach(pending, id_at, ctx.window, ctx.options, ctx.counts);
  }
  pending.clear();
}

std::optional<PositionBracket> BracketPosition(
    const std::vector<std::pair<std::int64_t, core::Timestamp>>& kfs, core::Timestamp tau,
    bool extrapolate, bool allow_at_pose) {
  if (kfs.empty() || tau < kfs.front().second) return std::nullopt;
  auto hi = std::upper_bound(kfs.begin(), kfs.end(), tau,
                             [](core::Timestamp t, const auto& kv) { return t < kv.second; });
  PositionBracket b;
  auto lo = std::prev(hi);
  if (allow_at_pose && std::llabs(tau - lo->second) < 1000) {
    b.a = lo->first;
    b.a_ns = lo->second;
    return b;
  }
  if (hi == kfs.end()) {
    if (!extrapolate || kfs.size() < 2) return std::nullopt;
    hi = lo;
    lo = std::prev(lo);
  }
  b.a = lo->first;
  b.a_ns = lo->second;
  b.b = hi->first;
  b.b_ns = hi->second;
  return b;
}

namespace {

// A new or reset alignment: its blocks (values as set), and on its first entry its priors.
void AttachAlignment(MakerContext& ctx) {
  GeoAlignmentState& s = *ctx.graph.alignment();
  const frontends::GeoAlignment& a = s.settings;
  const bool first = !s.in_window;
  ctx.graph.SetSharedBlock(BlockKind::kAlignment, AlignmentValues(a), !a.estimate_alignment);
  ctx.graph.SetSharedBlock(BlockKind::kTimeOffset, {a.time_offset_s}, !a.estimate_time_offset);
  if (a.estimate_scale) ctx.graph.SetSharedBlock(BlockKind::kGeoScale, {a.scale}, false);
  if (first && a.estimate_scale) {
    WindowFactor f = MakeGeoScalePrior(1.0, a.scale_sigma);
    ctx.window.AddFactor(f);
    ctx.graph.Archive(f);
  }
  if (first && a.estimate_alignment)
    ctx.window.AddFactor(MakeAlignmentPrior(a, a.translation_sigma_m, a.rotation_sigma_rad));
  if (first && a.estimate_time_offset) {
    WindowFactor f =
        MakeTimeOffsetPrior(a.time_offset_s, ctx.estimator_options.time_offset_prior_sigma_s);
    ctx.window.AddFactor(f);
    ctx.graph.Archive(f);
  }
  s.in_window = true;
  s.changed = false;
  s.path_m = 0.0;
  s.path_last.reset();
  s.held = false;
}

}  // namespace

void FactorMaker<core::PositionConstraint>::Make(std::vector<core::PositionConstraint>& pending,
                                                 MakerContext& ctx) {
  if (ctx.phase == AttachPhase::kArchive || !ctx.graph.alignment()) return;
  if (ctx.graph.alignment()->changed) AttachAlignment(ctx);
  const frontends::GeoAlignment a = *ctx.graph.GeoAlignment();
  const bool final = ctx.phase == AttachPhase::kFinal;
  std::vector<std::pair<std::int64_t, core::Timestamp>> in_window;
  for (const auto& [id, s] : ctx.window.States()) in_window.emplace_back(id, s.stamp_ns);
  std::vector<core::PositionConstraint> still_pending;
  for (const auto& c : pending) {
    const core::Timestamp tau = c.stamp_ns + core::FromSeconds(a.time_offset_s);
    if (!final && !in_window.empty() && tau > in_window.back().second) {
      still_pending.push_back(c);
      continue;
    }
    ctx.graph.ArchivePosition(c);
    const auto bracket = BracketPosition(in_window, tau, final, !a.estimate_time_offset);
    if (!bracket) {
      ctx.counts.Add("gnss_batch_only");
      continue;
    }
    ctx.window.AddFactor(MakePositionFactor(c, *bracket, a, ctx.options));
    ctx.counts.Add("gnss_attached");
  }
  pending = std::move(still_pending);
}

}  // namespace fieldslam::backends
