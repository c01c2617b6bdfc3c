#include "eval/evaluate.hpp"

#include <cstdio>

#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/strings.hpp"

namespace fieldslam::eval {

const char* ToString(Metric metric) { return metric == Metric::kApe ? "ape" : "rpe"; }

namespace {

std::string Title(const EvalOptions& o, const std::string& unit) {
  std::string t = o.metric == Metric::kApe ? "APE" : "RPE";
  t += std::string(" w.r.t. ") + Description(o.relation);
  if (!unit.empty()) t += " (" + unit + ")";
  if (o.metric == Metric::kRpe) {
    t += "\nfor delta = " + core::FormatDouble(o.rpe.delta) + " (" + Description(o.rpe.unit) + ")" +
         (o.rpe.all_pairs ? " using all pairs" : " using consecutive pairs");
  }
  switch (o.alignment.mode) {
    case AlignmentMode::kSE3:
      t += "\n(with SE(3) Umeyama alignment)";
      break;
    case AlignmentMode::kSim3:
      t += "\n(with Sim(3) Umeyama alignment)";
      break;
    case AlignmentMode::kScaleOnly:
      t += "\n(scale corrected)";
      break;
    case AlignmentMode::kOrigin:
      t += "\n(with origin alignment)";
      break;
    case AlignmentMode::kNone:
      t += "\n(not aligned)";
      break;
  }
  const bool umeyama = o.alignment.mode == AlignmentMode::kSE3 ||
                       o.alignment.mode == AlignmentMode::kSim3 ||
                       o.alignment.mode == AlignmentMode::kScaleOnly;
  if (umeyama && o.alignment.n_to_align != -1) {
    t += " (aligned poses: " + std::to_string(o.alignment.n_to_align) + ")";
  }
  return t;
}

}  // namespace

AlignedPair AssociateAndAlign(const io::TrajectoryTable& ref, const io::TrajectoryTable& est,
                              const EvalOptions& options) {
  if (ref.size() == 0) core::ThrowInput(ref.source, std::nullopt, "trajectory has no poses");
  if (est.size() == 0) core::ThrowInput(est.source, std::nullopt, "trajectory has no poses");
  AlignedPair out;
  if (options.association.by_index) {
    out.association = AssociateByIndex(ref.size(), est.size());
  } else {
    if (!ref.has_stamps() || !est.has_stamps()) {
      core::ThrowInvalidArgument(
          "time association needs stamps on both trajectories (use index association for "
          "KITTI files)");
    }
    out.association = AssociateByTime(ref.stamps_s, est.stamps_s, options.association);
  }
  const std::size_t n = out.association.size();
  bool identity = n == ref.size();
  for (std::size_t k = 0; identity && k < n; ++k) identity = out.association.ref_ids[k] == k;
  if (identity) {
    out.ref = std::shared_ptr<const std::vector<Pose34>>(std::shared_ptr<void>(), &ref.poses);
  } else {
    auto gathered = std::make_shared<std::vector<Pose34>>();
    core::ReserveLarge(*gathered, n);
    gathered->resize(n);
    for (std::size_t k = 0; k < n; ++k) (*gathered)[k] = ref.poses[out.association.ref_ids[k]];
    out.ref = std::move(gathered);
  }
  core::ReserveLarge(out.est, n);
  out.est.resize(n);
  if (est.has_stamps()) out.est_stamps_s.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    out.est[k] = est.poses[out.association.est_ids[k]];
    if (est.has_stamps()) out.est_stamps_s[k] = est.stamps_s[out.association.est_ids[k]];
  }
  out.alignment = EstimateAlignment(*out.ref, out.est, options.alignment);
  ApplyAlignmentInPlace(out.alignment, out.est);
  return out;
}

EvalResult Evaluate(const io::TrajectoryTable& ref, const io::TrajectoryTable& est,
                    const EvalOptions& options, const core::LoggerPtr& logger) {
  EvalResult r;
  r.options = options;
  r.ref_name = ref.source;
  r.est_name = est.source;
  r.unit = UnitOf(options.relation);
  r.title = Title(options, r.unit);

  AlignedPair a = AssociateAndAlign(ref, est, options);
  r.association = a.association;
  r.alignment = a.alignment;
  if (!a.alignment.note.empty()) r.warnings.push_back(a.alignment.note);
  const std::vector<Pose34>& ref_poses = *a.ref;
  const std::size_t n = ref_poses.size();
  if (!options.association.by_index && r.association.size() < r.association.max_pairs) {
    char buf[200];
    std::snprintf(buf, sizeof(buf),
                  "associated %zu of max. %zu poses (t_max_diff %g s, t_offset %g s)",
                  r.association.size(), r.association.max_pairs, options.association.max_diff_s,
                  options.association.offset_s);
    logger->Debug(buf);
  }
  if (options.alignment.n_to_align > 0 &&
      static_cast<std::size_t>(options.alignment.n_to_align) > n) {
    r.warnings.push_back("n_to_align " + std::to_string(options.alignment.n_to_align) +
                         " exceeds the " + std::to_string(n) + " associated poses; all were used");
  }
  const std::size_t renorm = ref.renormalized_quaternions + est.renormalized_quaternions;
  if (renorm > 0) {
    r.warnings.push_back(std::to_string(renorm) +
                         " input quaternion(s) were not of unit norm and were normalized");
  }

  const std::vector<double> ref_dist = AccumulatedDistances(ref_poses);
  r.ref_path_length_m = ref_dist.empty() ? 0.0 : ref_dist.back();
  std::vector<std::size_t> error_index;  // associated index each error belongs to
  if (options.metric == Metric::kApe) {
    r.errors = ApeErrors(ref_poses, a.est, options.relation);
    core::ReserveLarge(error_index, n);
    error_index.resize(n);
    for (std::size_t k = 0; k < n; ++k) error_index[k] = k;
  } else {
    r.pairs = RpePairs(options.rpe.pairs_from_reference ? ref_poses : a.est, options.rpe);
    r.errors = RpeErrors(ref_poses, a.est, r.pairs, options.relation);
    for (const auto& p : r.pairs) error_index.push_back(p.second);
  }
  r.stats = ComputeStatistics(r.errors);

  if (options.keep_positions) {
    r.ref_positions.resize(n);
    r.est_positions.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      r.ref_positions[k] = ref_poses[k].col(3);
      r.est_positions[k] = a.est[k].col(3);
    }
  }
  if (!ref.accuracy_m.empty()) {
    r.ref_accuracy_m.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      r.ref_accuracy_m[k] = ref.accuracy_m[r.association.ref_ids[k]];
    }
  }
  r.error_distances_m.reserve(error_index.size());
  for (std::size_t k : error_index) r.error_distances_m.push_back(ref_dist[k]);
  if (!a.est_stamps_s.empty()) {
    r.error_times_s.reserve(error_index.size());
    for (std::size_t k : error_index) {
      r.error_times_s.push_back(a.est_stamps_s[k] - a.est_stamps_s[0]);
    }
  }
  for (const auto& w : r.warnings) logger->Warn(w);
  return r;
}

}  // namespace fieldslam::eval
