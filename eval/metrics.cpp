#include "eval/metrics.hpp"

#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/memory.hpp"
#include "core/strings.hpp"

namespace fieldslam::eval {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kRadToDeg = 180.0 / kPi;
}  // namespace

const char* OptionName(PoseRelation r) {
  switch (r) {
    case PoseRelation::kTranslation:
      return "trans_part";
    case PoseRelation::kRotationPart:
      return "rot_part";
    case PoseRelation::kFull:
      return "full";
    case PoseRelation::kAngleDeg:
      return "angle_deg";
    case PoseRelation::kAngleRad:
      return "angle_rad";
    case PoseRelation::kPointDistance:
      return "point_distance";
  }
  return "unknown";
}

const char* Description(PoseRelation r) {
  switch (r) {
    case PoseRelation::kTranslation:
      return "translation part";
    case PoseRelation::kRotationPart:
      return "rotation part";
    case PoseRelation::kFull:
      return "full transformation";
    case PoseRelation::kAngleDeg:
    case PoseRelation::kAngleRad:
      return "rotation angle";
    case PoseRelation::kPointDistance:
      return "point distance";
  }
  return "unknown";
}

const char* UnitOf(PoseRelation r) {
  switch (r) {
    case PoseRelation::kTranslation:
    case PoseRelation::kPointDistance:
      return "m";
    case PoseRelation::kAngleDeg:
      return "deg";
    case PoseRelation::kAngleRad:
      return "rad";
    case PoseRelation::kRotationPart:
    case PoseRelation::kFull:
      return "";
  }
  return "";
}

PoseRelation ParsePoseRelation(const std::string& name) {
  for (PoseRelation r :
       {PoseRelation::kTranslation, PoseRelation::kRotationPart, PoseRelation::kFull,
        PoseRelation::kAngleDeg, PoseRelation::kAngleRad, PoseRelation::kPointDistance}) {
    if (name == OptionName(r)) return r;
  }
  core::ThrowInvalidArgument("unknown pose relation '" + name +
                             "' (expected full, trans_part, rot_part, angle_deg, angle_rad or "
                             "point_distance)");
}

const char* OptionName(DeltaUnit u) {
  switch (u) {
    case DeltaUnit::kFrames:
      return "f";
    case DeltaUnit::kMeters:
      return "m";
    case DeltaUnit::kDegrees:
      return "d";
    case DeltaUnit::kRadians:
      return "r";
  }
  return "?";
}

const char* Description(DeltaUnit u) {
  switch (u) {
    case DeltaUnit::kFrames:
      return "frames";
    case DeltaUnit::kMeters:
      return "m";
    case DeltaUnit::kDegrees:
      return "deg";
    case DeltaUnit::kRadians:
      return "rad";
  }
  return "?";
}

DeltaUnit ParseDeltaUnit(const std::string& name) {
  if (name == "f") return DeltaUnit::kFrames;
  if (name == "m") return DeltaUnit::kMeters;
  if (name == "d") return DeltaUnit::kDegrees;
  if (name == "r") return DeltaUnit::kRadians;
  core::ThrowInvalidArgument("unknown delta unit '" + name + "' (expected f, m, d or r)");
}

Statistics ComputeStatistics(const std::vector<double>& errors) {
  if (errors.empty()) core::ThrowNumerical("no error values to summarize");
  Statistics s;
  s.count = errors.size();
  const double n = static_cast<double>(errors.size());
  double sum = 0.0;
  double sse = 0.0;
  s.min = errors[0];
  s.max = errors[0];
  for (double e : errors) {
    if (!std::isfinite(e)) core::ThrowNumerical("an error value is not finite");
    sum += e;
    sse += e * e;
    s.min = std::min(s.min, e);
    s.max = std::max(s.max, e);
  }
  s.mean = sum / n;
  s.sse = sse;
  s.rmse = std::sqrt(sse / n);
  double var = 0.0;
  for (double e : errors) var += (e - s.mean) * (e - s.mean);
  s.std = std::sqrt(var / n);
  std::vector<double> sorted;
  core::ReserveLarge(sorted, errors.size());
  sorted.assign(errors.begin(), errors.end());
  const std::size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(mid), sorted.end());
  const double upper = sorted[mid];
  if (sorted.size() % 2 == 1) {
    s.median = upper;
  } else {
    const double lower =
        *std::max_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(mid));
    s.median = 0.5 * (lower + upper);
  }
  return s;
}

double RotationAngle(const Eigen::Matrix3d& m) {
  const double tr = m.trace();
  double q[4];  // x, y, z, w
  // scipy's argmax over (m00, m11, m22, trace) takes the first maximum.
  double first_best = m(0, 0);
  int choice = 0;
  const double decision[4] = {m(0, 0), m(1, 1), m(2, 2), tr};
  for (int i = 1; i < 4; ++i) {
    if (decision[i] > first_best) {
      first_best = decision[i];
      choice = i;
    }
  }
  if (choice != 3) {
    const int i = choice;
    const int j = (i + 1) % 3;
    const int k = (j + 1) % 3;
    q[i] = 1.0 - tr + 2.0 * m(i, i);
    q[j] = m(j, i) + m(i, j);
    q[k] = m(k, i) + m(i, k);
    q[3] = m(k, j) - m(j, k);
  } else {
    q[0] = m(2, 1) - m(1, 2);
    q[1] = m(0, 2) - m(2, 0);
    q[2] = m(1, 0) - m(0, 1);
    q[3] = 1.0 + tr;
  }
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  if (!(norm > 0.0) || !std::isfinite(norm)) {
    core::ThrowNumerical("rotation angle of a non-finite or zero matrix");
  }
  const double v = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2]) / norm;
  const double w = std::abs(q[3]) / norm;
  return 2.0 * std::atan2(v, w);
}

Pose34 InverseSE3(const Pose34& p) {
  Pose34 out;
  out.leftCols<3>() = p.leftCols<3>().transpose();
  out.col(3) = -(out.leftCols<3>() * p.col(3));
  return out;
}

Pose34 Compose(const Pose34& a, const Pose34& b) {
  Pose34 out;
  out.leftCols<3>() = a.leftCols<3>() * b.leftCols<3>();
  out.col(3) = a.leftCols<3>() * b.col(3) + a.col(3);
  return out;
}

Pose34 Relative(const Pose34& a, const Pose34& b) { return Compose(InverseSE3(a), b); }

double ReduceError(const Pose34& E, PoseRelation relation) {
  switch (relation) {
    case PoseRelation::kTranslation:
    case PoseRelation::kPointDistance:
      return E.col(3).norm();
    case PoseRelation::kRotationPart:
      return (E.leftCols<3>() - Eigen::Matrix3d::Identity()).norm();
    case PoseRelation::kFull: {
      Pose34 d = E;
      d.leftCols<3>() -= Eigen::Matrix3d::Identity();
      return d.norm();  // the bottom row of E - I_4 is zero
    }
    case PoseRelation::kAngleDeg:
      return RotationAngle(E.leftCols<3>()) * kRadToDeg;
    case PoseRelation::kAngleRad:
      return RotationAngle(E.leftCols<3>());
  }
  return 0.0;
}

std::vector<double> ApeErrors(const std::vector<Pose34>& ref, const std::vector<Pose34>& est,
                              PoseRelation relation) {
  if (ref.size() != est.size()) {
    core::ThrowInvalidArgument("APE: trajectories must have the same number of poses");
  }
  std::vector<double> e;
  core::ReserveLarge(e, ref.size());
  e.resize(ref.size());
  if (relation == PoseRelation::kTranslation || relation == PoseRelation::kPointDistance) {
    for (std::size_t i = 0; i < ref.size(); ++i) e[i] = (est[i].col(3) - ref[i].col(3)).norm();
  } else {
    for (std::size_t i = 0; i < ref.size(); ++i) {
      e[i] = ReduceError(Relative(est[i], ref[i]), relation);
    }
  }
  return e;
}

std::vector<double> AccumulatedDistances(const std::vector<Pose34>& poses) {
  std::vector<double> d;
  core::ReserveLarge(d, poses.size());
  d.resize(poses.size(), 0.0);
  for (std::size_t i = 1; i < poses.size(); ++i) {
    d[i] = d[i - 1] + (poses[i - 1].col(3) - poses[i].col(3)).norm();
  }
  return d;
}

namespace {

std::vector<IdPair> PairsByIndex(std::size_t n, std::size_t delta, bool all_pairs) {
  std::vector<IdPair> pairs;
  if (all_pairs) {
    if (delta < n) core::ReserveLarge(pairs, n - delta);
    for (std::size_t i = 0; i + delta < n; ++i) pairs.emplace_back(i, i + delta);
  } else {
    pairs.reserve(n / std::max<std::size_t>(delta, 1) + 1);
    for (std::size_t i = 0; i + delta < n; i += delta) pairs.emplace_back(i, i + delta);
  }
  return pairs;
}

std::vector<IdPair> PairsByPath(const std::vector<Pose34>& poses, double delta, double tol,
                                bool all_pairs) {
  std::vector<IdPair> pairs;
  if (all_pairs) {
    const std::vector<double> dist = AccumulatedDistances(poses);
    const std::size_t n = dist.size();
    std::vector<double> from_here;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      // evo: argmin |(dist[j] - dist[i]) - delta| over j > i (first index on ties).
      auto err = [&](std::size_t j) { return std::abs((dist[j] - dist[i]) - delta); };
      std::size_t lo = i + 1;
      std::size_t hi = n;  // first j with dist[j] - dist[i] >= delta
      while (lo < hi) {
        const std::size_t mid = lo + (hi - lo) / 2;
        if ((dist[mid] - dist[i]) - delta >= 0.0) {
          hi = mid;
        } else {
          lo = mid + 1;
        }
      }
      std::size_t c = lo;
      if (c == n) {
        c = n - 1;
      } else if (c > i + 1 && err(c - 1) <= err(c)) {
        c = c - 1;
      }
      while (c > i + 1 && err(c - 1) == err(c)) --c;
      if (err(c) > tol) continue;
      pairs.emplace_back(i, c);
    }
  } else {
    std::vector<std::size_t> ids;
    double current = 0.0;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      if (i > 0) current += (poses[i].col(3) - poses[i - 1].col(3)).norm();
      if (current >= delta) {
        ids.push_back(i);
        current = 0.0;
      }
    }
    for (std::size_t k = 0; k + 1 < ids.size(); ++k) pairs.emplace_back(ids[k], ids[k + 1]);
  }
  return pairs;
}

std::vector<IdPair> PairsByAngle(const std::vector<Pose34>& poses, double delta_rad, double tol_rad,
                                 bool all_pairs) {
  std::vector<IdPair> pairs;
  const std::size_t n = poses.size();
  if (all_pairs) {
    const double lower = delta_rad - tol_rad;
    const double upper = delta_rad + tol_rad;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      const Eigen::Matrix3d ri_t = poses[i].leftCols<3>().transpose();
      for (std::size_t j = i + 1; j < n; ++j) {
        const double a = RotationAngle(ri_t * poses[j].leftCols<3>());
        if (lower <= a && a <= upper) pairs.emplace_back(i, j);
      }
    }
  } else {
    double accumulated = 0.0;
    std::size_t start = 0;
    for (std::size_t i = 0; i + 1 < n; ++i) {
      accumulated += RotationAngle(poses[i].leftCols<3>().transpose() * poses[i + 1].leftCols<3>());
      if (accumulated >= delta_rad) {
        pairs.emplace_back(start, i + 1);
        accumulated = 0.0;
        start = i + 1;
      }
    }
  }
  return pairs;
}

}  // namespace

std::vector<IdPair> RpePairs(const std::vector<Pose34>& poses, const RpeOptions& o) {
  if (!std::isfinite(o.delta) || !(o.delta > 0.0)) {
    core::ThrowInvalidArgument("RPE delta must be a positive number, got " +
                               core::FormatDouble(o.delta));
  }
  if (!(o.rel_delta_tol >= 0.0)) core::ThrowInvalidArgument("delta_tol must be >= 0");
  std::vector<IdPair> pairs;
  switch (o.unit) {
    case DeltaUnit::kFrames:
      if (o.delta != std::floor(o.delta) || o.delta > 1e15) {
        core::ThrowInvalidArgument("RPE delta in frames must be an integer, got " +
                                   core::FormatDouble(o.delta));
      }
      pairs = PairsByIndex(poses.size(), static_cast<std::size_t>(o.delta), o.all_pairs);
      break;
    case DeltaUnit::kMeters:
      pairs = PairsByPath(poses, o.delta, o.delta * o.rel_delta_tol, o.all_pairs);
      break;
    case DeltaUnit::kDegrees:
    case DeltaUnit::kRadians: {
      const bool deg = o.unit == DeltaUnit::kDegrees;
      if (o.delta > (deg ? 180.0 : kPi)) {
        core::ThrowInvalidArgument(deg ? "RPE delta angle must be within [0, 180] deg"
                                       : "RPE delta angle must be within [0, pi] rad");
      }
      const double to_rad = deg ? 1.0 / kRadToDeg : 1.0;
      pairs =
          PairsByAngle(poses, o.delta * to_rad, o.delta * o.rel_delta_tol * to_rad, o.all_pairs);
      break;
    }
  }
  if (pairs.empty()) {
    throw core::Error(core::ErrorKind::kInput, {},
                      "RPE delta = " + core::FormatDouble(o.delta) + " (" + Description(o.unit) +
                          ") produced no pose pair among " + std::to_string(poses.size()) +
                          " poses; try a smaller delta or a larger tolerance");
  }
  return pairs;
}

std::vector<double> RpeErrors(const std::vector<Pose34>& ref, const std::vector<Pose34>& est,
                              const std::vector<IdPair>& pairs, PoseRelation relation) {
  if (ref.size() != est.size()) {
    core::ThrowInvalidArgument("RPE: trajectories must have the same number of poses");
  }
  std::vector<double> e;
  core::ReserveLarge(e, pairs.size());
  e.resize(pairs.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto [i, j] = pairs[k];
    if (relation == PoseRelation::kPointDistance) {
      e[k] =
          std::abs((ref[i].col(3) - ref[j].col(3)).norm() - (est[i].col(3) - est[j].col(3)).norm());
      continue;
    }
    const Pose34 q_rel = Relative(ref[i], ref[j]);
    const Pose34 p_rel = Relative(est[i], est[j]);
    e[k] = ReduceError(Relative(q_rel, p_rel), relation);
  }
  return e;
}

}  // namespace fieldslam::eval
