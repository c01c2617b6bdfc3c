#include "eval/rpe_for_each.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <set>

#include "core/error.hpp"

namespace fieldslam::eval {

namespace {

using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

/// Old evo's lie_algebra.so3_log angle: arccos of the clamped (tr R - 1) / 2, rad.
double So3LogAngle(const Eigen::Matrix3d& R) {
  return std::acos(std::min(1.0, std::max(-1.0, (R.trace() - 1.0) / 2.0)));
}

/// Absolute rotation angle of each pose, deg.
std::vector<double> AbsoluteAnglesDeg(const std::vector<Pose34>& poses) {
  std::vector<double> a(poses.size());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    a[i] = So3LogAngle(poses[i].leftCols<3>()) * 180.0 / kPi;
  }
  return a;
}

/// evo's filters.bounded_binary_search over L(i, x), with L from prefix sums of step lengths.
std::vector<IdPair> PathPairs(const std::vector<Pose34>& poses, double target, double tol) {
  const long n = static_cast<long>(poses.size());
  std::vector<double> cum(poses.size(), 0.0);
  for (long k = 1; k < n; ++k) {
    const auto ku = static_cast<std::size_t>(k);
    cum[ku] = cum[ku - 1] + (poses[ku].col(3) - poses[ku - 1].col(3)).norm();
  }
  const double lower = target - tol;
  const double upper = target + tol;
  std::vector<IdPair> pairs;
  for (long i = 0; i < n; ++i) {
    // arc_len(positions[i:x+1]): 0 for x <= i, the slice clamps at the end.
    const auto arc = [&](long x) {
      x = std::min(x, n - 1);
      return x <= i ? 0.0 : cum[static_cast<std::size_t>(x)] - cum[static_cast<std::size_t>(i)];
    };
    long start = 0;
    long end = n - 1;
    long mid = -1;
    bool found = false;
    while (start <= end && !found) {
      mid = (start + end) / 2;
      const double val = arc(mid);
      if (lower <= val && val <= upper) {
        const double residual = std::abs(val - target);
        if (std::abs(arc(mid - 1) - target) <= residual) {
          end = mid - 1;
          continue;
        }
        if (std::abs(arc(mid + 1) - target) < residual) {
          start = mid + 1;
          continue;
        }
        found = true;
      }
      if (!found) {
        if (target < val) {
          end = mid - 1;
        } else {
          start = mid + 1;
        }
      }
    }
    if (found) pairs.emplace_back(static_cast<std::size_t>(i), static_cast<std::size_t>(mid));
  }
  return pairs;
}

std::vector<IdPair> AnglePairs(const std::vector<Pose34>& poses, double delta_deg) {
  const std::vector<double> angles = AbsoluteAnglesDeg(poses);
  std::vector<std::size_t> ids = {0};
  double previous = angles.empty() ? 0.0 : angles[0];
  double current = 0.0;
  for (std::size_t i = 0; i < angles.size(); ++i) {
    current += std::abs(angles[i] - previous);
    previous = angles[i];
    if (current >= delta_deg) {
      ids.push_back(i);
      current = 0.0;
    }
  }
  std::vector<IdPair> pairs;
  for (std::size_t k = 1; k < ids.size(); ++k) pairs.emplace_back(ids[k - 1], ids[k]);
  return pairs;
}

double TimeStep(const std::vector<double>& stamps_s, std::size_t k) {
  const double dt = stamps_s[k + 1] - stamps_s[k];
  if (!(dt > 0.0)) {
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "speed sub-sequences need increasing stamps; stamps %.9f and %.9f s (associated "
                  "poses %zu and %zu) are not",
                  stamps_s[k], stamps_s[k + 1], k, k + 1);
    core::ThrowInput("", std::nullopt, buf);
  }
  return dt;
}

std::vector<IdPair> SpeedPairs(const std::vector<Pose34>& poses,
                               const std::vector<double>& stamps_s, bool angular, double speed,
                               double tol) {
  const std::vector<double> angles = angular ? AbsoluteAnglesDeg(poses) : std::vector<double>();
  std::vector<IdPair> pairs;
  for (std::size_t k = 0; k + 1 < poses.size(); ++k) {
    const double dt = TimeStep(stamps_s, k);
    const double v = angular ? (angles[k + 1] - angles[k]) / dt
                             : (poses[k + 1].col(3) - poses[k].col(3)).norm() / dt;
    if (speed - tol <= v && v <= speed + tol) pairs.emplace_back(k, k + 1);
  }
  return pairs;
}

/// Old evo's PoseRelation values, which its title used.
const char* OldRelationName(PoseRelation r) {
  switch (r) {
    case PoseRelation::kAngleDeg:
      return "rotation angle in degrees";
    case PoseRelation::kAngleRad:
      return "rotation angle in radians";
    default:
      return "translation part";
  }
}

std::string Title(const RpeForEachOptions& o) {
  std::string t = std::string("mean RPE w.r.t. ") + OldRelationName(o.relation) +
                  "\nfor different " + ToString(o.mode) + " sub-sequences";
  switch (o.alignment) {
    case AlignmentMode::kSE3:
      return t + "\n(with SE(3) Umeyama alignment)";
    case AlignmentMode::kSim3:
      return t + "\n(with Sim(3) Umeyama alignment)";
    case AlignmentMode::kScaleOnly:
      return t + "\n(scale corrected)";
    default:
      return t + "\n(not aligned)";
  }
}

/// Python's str() of a float ("10.0", "2.5", "1e-05"), as evo's stats.json keys.
std::string PyFloat(double v) {
  char buf[64];
  int p = 1;
  for (; p < 17; ++p) {
    std::snprintf(buf, sizeof(buf), "%.*g", p, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  if (v == 0.0) return "0.0";
  const int exp10 = static_cast<int>(std::floor(std::log10(std::abs(v))));
  if (exp10 >= -4 && exp10 < 16) {
    std::snprintf(buf, sizeof(buf), "%.*f", std::max(p - 1 - exp10, 1), v);
  } else {
    std::snprintf(buf, sizeof(buf), "%.*e", p - 1, v);
  }
  return buf;
}

json StatsJson(const Statistics& s) {
  return {{"rmse", s.rmse}, {"mean", s.mean}, {"median", s.median}, {"std", s.std},
          {"min", s.min},   {"max", s.max},   {"sse", s.sse},       {"count", s.count}};
}

}  // namespace

const char* ToString(SubsequenceMode mode) {
  switch (mode) {
    case SubsequenceMode::kPath:
      return "path";
    case SubsequenceMode::kAngle:
      return "angle";
    case SubsequenceMode::kSpeed:
      return "speed";
    case SubsequenceMode::kAngularSpeed:
      return "angular_speed";
  }
  return "?";
}

const char* BinUnit(SubsequenceMode mode) {
  switch (mode) {
    case SubsequenceMode::kPath:
      return "m";
    case SubsequenceMode::kAngle:
      return "deg";
    case SubsequenceMode::kSpeed:
      return "m/s";
    case SubsequenceMode::kAngularSpeed:
      return "deg/s";
  }
  return "?";
}

SubsequenceMode ParseSubsequenceMode(const std::string& name) {
  for (auto m : {SubsequenceMode::kPath, SubsequenceMode::kAngle, SubsequenceMode::kSpeed,
                 SubsequenceMode::kAngularSpeed}) {
    if (name == ToString(m)) return m;
  }
  core::ThrowInvalidArgument("unknown sub-sequence mode '" + name +
                             "' (expected path, angle, speed or angular_speed)");
}

std::vector<double> RpeForEachResult::Means() const {
  std::vector<double> m;
  for (const auto& b : bins) m.push_back(b.stats.mean);
  return m;
}

Association AssociateTwoPass(const std::vector<double>& ref_stamps_s,
                             const std::vector<double>& est_stamps_s,
                             const AssociationOptions& options) {
  if (!(options.max_diff_s >= 0.0) || !std::isfinite(options.offset_s)) {
    core::ThrowInvalidArgument("t_max_diff must be >= 0 and t_offset finite");
  }
  const bool est_longer = est_stamps_s.size() > ref_stamps_s.size();
  const auto& longer = est_longer ? est_stamps_s : ref_stamps_s;
  const auto& shorter = est_longer ? ref_stamps_s : est_stamps_s;
  // Offsets bring both to the estimate's clock + offset.
  const double long_offset = est_longer ? options.offset_s : -options.offset_s;
  std::vector<std::size_t> kept, long_ids, selected_ids, short_ids;
  MatchingTimeIndices(shorter, longer, options.max_diff_s, long_offset, kept, long_ids);
  std::vector<double> selected(long_ids.size());
  for (std::size_t k = 0; k < long_ids.size(); ++k) selected[k] = longer[long_ids[k]];
  MatchingTimeIndices(selected, shorter, options.max_diff_s, -long_offset, selected_ids, short_ids);
  if (selected_ids.empty()) {
    core::ThrowInput("", std::nullopt,
                     "no matching time stamps between reference and estimate (t_max_diff " +
                         PyFloat(options.max_diff_s) + " s, t_offset " + PyFloat(options.offset_s) +
                         " s)");
  }
  Association a;
  a.max_diff_s = options.max_diff_s;
  a.offset_s = options.offset_s;
  a.max_pairs = shorter.size();
  for (std::size_t k = 0; k < selected_ids.size(); ++k) {
    const std::size_t l = long_ids[selected_ids[k]];
    const std::size_t s = short_ids[k];
    a.ref_ids.push_back(est_longer ? s : l);
    a.est_ids.push_back(est_longer ? l : s);
  }
  a.unique_ref = std::set<std::size_t>(a.ref_ids.begin(), a.ref_ids.end()).size();
  return a;
}

std::vector<IdPair> SubsequencePairs(const std::vector<Pose34>& poses,
                                     const std::vector<double>& stamps_s, SubsequenceMode mode,
                                     double bin, double tol) {
  if ((mode == SubsequenceMode::kSpeed || mode == SubsequenceMode::kAngularSpeed) &&
      stamps_s.size() != poses.size()) {
    core::ThrowInvalidArgument(std::string("time stamps are required for mode ") + ToString(mode));
  }
  switch (mode) {
    case SubsequenceMode::kPath:
      return PathPairs(poses, bin, tol);
    case SubsequenceMode::kAngle:
      return AnglePairs(poses, bin);
    case SubsequenceMode::kSpeed:
      return SpeedPairs(poses, stamps_s, false, bin, tol);
    case SubsequenceMode::kAngularSpeed:
      return SpeedPairs(poses, stamps_s, true, bin, tol);
  }
  return {};
}

RpeForEachResult EvaluateRpeForEach(const io::TrajectoryTable& ref, const io::TrajectoryTable& est,
                                    const RpeForEachOptions& options,
                                    const core::LoggerPtr& logger) {
  const auto& o = options;
  if (o.bins.empty() || o.bins.size() != o.rel_tols.size()) {
    core::ThrowInvalidArgument(
        "bins and tolerances must be given, as many of one as of the "
        "other (got " +
        std::to_string(o.bins.size()) + " bins, " + std::to_string(o.rel_tols.size()) +
        " tolerances)");
  }
  for (std::size_t k = 0; k < o.bins.size(); ++k) {
    if (!(o.bins[k] > 0.0) || !std::isfinite(o.bins[k]) || !(o.rel_tols[k] >= 0.0) ||
        !std::isfinite(o.rel_tols[k])) {
      core::ThrowInvalidArgument("bins must be positive and tolerances >= 0 (bin " +
                                 PyFloat(o.bins[k]) + ", tolerance " + PyFloat(o.rel_tols[k]) +
                                 ")");
    }
  }
  if (o.relation != PoseRelation::kTranslation && o.relation != PoseRelation::kAngleDeg &&
      o.relation != PoseRelation::kAngleRad) {
    core::ThrowInvalidArgument("rpe-for-each measures trans_part, angle_deg or angle_rad");
  }
  if (o.alignment == AlignmentMode::kOrigin) {
    core::ThrowInvalidArgument("rpe-for-each aligns with Umeyama only (-a, -s)");
  }
  RpeForEachResult r;
  r.options = o;
  r.ref_name = ref.source;
  r.est_name = est.source;
  r.title = Title(o);
  r.unit = UnitOf(o.relation);
  const bool by_time = !o.association.by_index && ref.has_stamps() && est.has_stamps();
  r.association = by_time ? AssociateTwoPass(ref.stamps_s, est.stamps_s, o.association)
                          : AssociateByIndex(ref.size(), est.size());
  const std::size_t n = r.association.size();
  std::vector<Pose34> ref_poses(n), est_poses(n);
  std::vector<double> ref_stamps;
  for (std::size_t k = 0; k < n; ++k) {
    ref_poses[k] = ref.poses[r.association.ref_ids[k]];
    est_poses[k] = est.poses[r.association.est_ids[k]];
    if (ref.has_stamps()) ref_stamps.push_back(ref.stamps_s[r.association.ref_ids[k]]);
  }
  r.alignment = EstimateAlignment(ref_poses, est_poses, AlignmentOptions{o.alignment, -1});
  if (o.alignment != AlignmentMode::kNone) ApplyAlignmentInPlace(r.alignment, est_poses);
  for (std::size_t b = 0; b < o.bins.size(); ++b) {
    RpeForEachBin bin;
    bin.bin = o.bins[b];
    bin.tol = o.bins[b] * o.rel_tols[b];
    const std::vector<IdPair> pairs =
        SubsequencePairs(ref_poses, ref_stamps, o.mode, bin.bin, bin.tol);
    if (pairs.empty()) {
      core::ThrowInput(ref.source, std::nullopt,
                       "bin " + PyFloat(bin.bin) + " (" + BinUnit(o.mode) +
                           ") produced no sub-sequence; try other bins or tolerances");
    }
    std::vector<double> errors(pairs.size());
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      const auto [i, j] = pairs[k];
      const Pose34 E =
          Relative(Relative(ref_poses[i], ref_poses[j]), Relative(est_poses[i], est_poses[j]));
      if (o.relation == PoseRelation::kTranslation) {
        errors[k] = E.col(3).norm();
      } else {
        const double a = So3LogAngle(E.leftCols<3>());
        errors[k] = o.relation == PoseRelation::kAngleDeg ? a * 180.0 / kPi : a;
      }
    }
    bin.pairs = pairs.size();
    bin.stats = ComputeStatistics(errors);
    logger->Debug("rpe-for-each: bin " + PyFloat(bin.bin) + " " + BinUnit(o.mode) + ": " +
                  std::to_string(bin.pairs) + " pairs");
    r.bins.push_back(bin);
  }
  return r;
}

std::string FormatRpeForEach(const RpeForEachResult& r) {
  std::string out = r.title + "\n\n";
  char buf[160];
  for (const auto& b : r.bins) {
    const std::string label = PyFloat(b.bin) + "(" + BinUnit(r.options.mode) + ")";
    std::snprintf(buf, sizeof(buf), "%14s\t%.6f\t(%zu pairs)\n", label.c_str(), b.stats.mean,
                  b.pairs);
    out += buf;
  }
  return out;
}

std::string RpeForEachToJson(const RpeForEachResult& r) {
  json j;
  j["metric"] = "rpe-for-each";
  j["title"] = r.title;
  j["ref_name"] = r.ref_name;
  j["est_name"] = r.est_name;
  j["mode"] = ToString(r.options.mode);
  j["pose_relation"] = OptionName(r.options.relation);
  j["unit"] = r.unit;
  j["bin_unit"] = BinUnit(r.options.mode);
  json stats = json::object();
  json bins = json::array();
  json per_bin = json::array();
  for (const auto& b : r.bins) {
    stats[PyFloat(b.bin)] = b.stats.mean;
    bins.push_back(b.bin);
    per_bin.push_back(
        {{"bin", b.bin}, {"tol", b.tol}, {"pairs", b.pairs}, {"stats", StatsJson(b.stats)}});
  }
  j["stats"] = stats;
  j["error_array"] = r.Means();
  j["bins"] = bins;
  j["per_bin"] = per_bin;
  j["association"] = {{"by_index", r.association.by_index},
                      {"pairs", r.association.size()},
                      {"max_pairs", r.association.max_pairs},
                      {"t_max_diff_s", r.association.max_diff_s},
                      {"t_offset_s", r.association.offset_s}};
  j["alignment"] = {{"mode", ToString(r.alignment.mode)}, {"scale", r.alignment.scale}};
  if (r.alignment.mode != AlignmentMode::kNone) {
    json m = json::array();
    const Eigen::Matrix4d s = r.alignment.Sim3Matrix();
    for (int a = 0; a < 4; ++a) m.push_back({s(a, 0), s(a, 1), s(a, 2), s(a, 3)});
    j["alignment"]["sim3"] = m;
  }
  return j.dump(2) + "\n";
}

}  // namespace fieldslam::eval
