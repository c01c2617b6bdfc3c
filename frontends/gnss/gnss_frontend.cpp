#include "frontends/gnss/gnss_frontend.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "frontends/gnss/geo_alignment.hpp"

namespace fieldslam::frontends::gnss {

namespace {

constexpr std::size_t kMaxBuffered = 500;

bool AllFinite(const core::GnssFix& f) {
  const bool pos = f.local ? f.local_position_m.allFinite()
                           : (std::isfinite(f.latitude_deg) && std::isfinite(f.longitude_deg) &&
                              std::isfinite(f.altitude_m));
  return pos && std::isfinite(f.horizontal_accuracy_m) && std::isfinite(f.vertical_accuracy_m);
}

double Horizontal(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a - b).head<2>().norm();
}

}  // namespace

GnssFrontend::GnssFrontend(const GnssOptions& options) : options_(options) {
  if (options_.lever_arm_m.size() != 3)
    throw core::Error(core::ErrorKind::kConfig, core::ErrorLocation{},
                      "gnss.lever_arm_m: expected 3 values (x, y, z in the body frame), got " +
                          std::to_string(options_.lever_arm_m.size()));
}

std::optional<core::PositionConstraint> GnssFrontend::ToConstraint(const core::GnssFix& fix,
                                                                   std::string* reason) {
  if (fix.status == core::GnssFix::Status::kNoFix) {
    *reason = "receiver reports no fix";
    return std::nullopt;
  }
  if (!AllFinite(fix)) {
    *reason = "non-finite position or accuracy";
    return std::nullopt;
  }
  const double h_in = fix.horizontal_accuracy_m;
  const double v_in = fix.vertical_accuracy_m;
  if (h_in < 0.0 || v_in < 0.0 ||
      (options_.max_accuracy_m > 0.0 &&
       (h_in > options_.max_accuracy_m || v_in > options_.max_accuracy_m))) {
    std::ostringstream s;
    s << "reported accuracy " << h_in << " m horizontal, " << v_in
      << " m vertical is negative or worse than gnss.max_accuracy_m = " << options_.max_accuracy_m;
    *reason = s.str();
    return std::nullopt;
  }
  core::PositionConstraint c;
  c.stamp_ns = fix.stamp_ns;
  c.p_body_antenna =
      Eigen::Vector3d(options_.lever_arm_m[0], options_.lever_arm_m[1], options_.lever_arm_m[2]);
  if (fix.local) {
    c.p_geo = fix.local_position_m;
  } else {
    if (std::abs(fix.latitude_deg) > 90.0 || std::abs(fix.longitude_deg) > 180.0) {
      *reason = "latitude/longitude out of range";
      return std::nullopt;
    }
    const core::Geodetic g{fix.latitude_deg, fix.longitude_deg, fix.altitude_m};
    if (!enu_) enu_.emplace(g);
    c.p_geo = enu_->ToEnu(g);
  }
  double h = h_in > 0.0 ? h_in * options_.accuracy_scale : options_.default_horizontal_sigma_m;
  double v = v_in > 0.0 ? v_in * options_.accuracy_scale
                        : (h_in > 0.0 ? 1.5 * h : options_.default_vertical_sigma_m);
  h = std::max(h, options_.min_sigma_m);
  v = std::max(v, options_.min_sigma_m);
  c.covariance = Eigen::Vector3d(h * h, h * h, v * v).asDiagonal();
  return c;
}

void GnssFrontend::Reject(const core::PositionConstraint* c, core::Timestamp stamp,
                          const std::string& why, EstimatorContext& ctx) {
  (void)c;
  counts_.Add("rejected");
  ctx.log().Warn("gnss: fix at t=" + core::FormatSeconds(stamp) + " s rejected: " + why);
}

void GnssFrontend::Consume(const core::Measurement& m, EstimatorContext& ctx) {
  const auto* fix = std::get_if<core::GnssFix>(&m);
  if (fix == nullptr) return;
  counts_.Add("fixes");
  if (last_stamp_ && fix->stamp_ns <= *last_stamp_) {
    Reject(nullptr, fix->stamp_ns,
           "stamp not after the previous fix (t=" + core::FormatSeconds(*last_stamp_) + " s)", ctx);
    return;
  }
  std::string reason;
  const bool had_origin = enu_.has_value();
  auto c = ToConstraint(*fix, &reason);
  if (!c) {
    Reject(nullptr, fix->stamp_ns, reason, ctx);
    return;
  }
  last_stamp_ = fix->stamp_ns;
  if (!had_origin && enu_) ctx.SetGeoOrigin(enu_->origin());

  if (last_accepted_) {
    const double dt = static_cast<double>(c->stamp_ns - last_accepted_->stamp_ns) * 1e-9;
    const double jump = (c->p_geo - last_accepted_->p_geo).norm();
    const double slack =
        3.0 * std::sqrt(c->covariance.trace() + last_accepted_->covariance.trace());
    if (jump > options_.max_speed_mps * dt + slack && rejected_run_.empty() &&
        !ctx.CurrentGeoAlignment()) {
      std::ostringstream s;
      s << "jump of " << jump << " m in " << dt
        << " s from the previous fix (gnss.max_speed_mps = " << options_.max_speed_mps << ")";
      Reject(&*c, c->stamp_ns, s.str(), ctx);
      return;
    }
  }
  if (!ctx.CurrentGeoAlignment()) {
    HandleBeforeAlignment(*c, ctx);
    return;
  }
  double d2 = 0.0;
  if (PassesGate(*c, ctx, *ctx.CurrentGeoAlignment(), &d2)) {
    rejected_run_.clear();
    last_accepted_ = *c;
    counts_.Add("accepted");
    ctx.Add(*c);
    return;
  }
  // A run of rejected fixes that agree with each other means the prediction drifted (a long
  // outage) rather than the receiver: accept them and go on from there.
  if (!rejected_run_.empty()) {
    const auto& prev = rejected_run_.back();
    const double dt = static_cast<double>(c->stamp_ns - prev.stamp_ns) * 1e-9;
    const double slack = 3.0 * std::sqrt(c->covariance.trace() + prev.covariance.trace());
    if ((c->p_geo - prev.p_geo).norm() > options_.max_speed_mps * dt + slack) rejected_run_.clear();
  }
  rejected_run_.push_back(*c);
  if (static_cast<int>(rejected_run_.size()) >= options_.reacquire_after_rejections) {
    ctx.log().Warn("gnss: re-acquired at t=" + core::FormatSeconds(c->stamp_ns) + " s after " +
                   std::to_string(rejected_run_.size()) +
                   " consistent fixes disagreed with the prediction");
    for (const auto& r : rejected_run_) {
      ctx.Add(r);
      counts_.Add("accepted");
    }
    counts_.Add("reacquisitions");
    // The run's earlier fixes were counted as rejected when they came; they are accepted now.
    counts_.Add("rejected", -(static_cast<double>(rejected_run_.size() - 1)));
    last_accepted_ = rejected_run_.back();
    rejected_run_.clear();
    return;
  }
  std::ostringstream s;
  s << "innovation chi-square " << d2 << " > gnss.gate_chi2 = " << options_.gate_chi2;
  Reject(&*c, c->stamp_ns, s.str(), ctx);
}

bool GnssFrontend::PassesGate(const core::PositionConstraint& c, EstimatorContext& ctx,
                              const GeoAlignment& alignment, double* d2) {
  const core::Timestamp tau = c.stamp_ns + core::FromSeconds(alignment.time_offset_s);
  const auto state = ctx.PredictState(tau);
  if (!state || options_.gate_chi2 <= 0.0) return true;
  const Eigen::Vector3d p_pred = alignment.T_geo_world * (state->T_world_body * c.p_body_antenna);
  const double since =
      last_accepted_ ? static_cast<double>(c.stamp_ns - last_accepted_->stamp_ns) * 1e-9 : 0.0;
  const double sigma = options_.gate_prediction_sigma_m + options_.gate_sigma_growth_mps * since;
  const Eigen::Matrix3d S = c.covariance + sigma * sigma * Eigen::Matrix3d::Identity();
  const Eigen::Vector3d nu = c.p_geo - p_pred;
  *d2 = nu.dot(S.ldlt().solve(nu));
  return *d2 <= options_.gate_chi2;
}

void GnssFrontend::HandleBeforeAlignment(const core::PositionConstraint& c, EstimatorContext& ctx) {
  last_accepted_ = c;
  std::string mode = options_.alignment;
  if (mode == "auto") mode = ctx.GravityAligned() ? "yaw" : "full";
  if (mode == "none") {
    GeoAlignment a;
    a.estimate_alignment = false;
    a.time_offset_s = options_.time_offset_s;
    a.estimate_time_offset = options_.estimate_time_offset;
    ctx.SetGeoAlignment(a);
    counts_.Add("accepted");
    ctx.Add(c);
    return;
  }
  buffer_.push_back(c);
  if (buffer_.size() > kMaxBuffered) buffer_.erase(buffer_.begin());
  if (static_cast<int>(buffer_.size()) < options_.alignment_min_fixes) return;
  double spread = 0.0;
  for (const auto& b : buffer_)
    spread = std::max(spread, Horizontal(b.p_geo, buffer_.front().p_geo));
  if (spread < options_.alignment_min_travel_m) return;

  const bool yaw_only = mode == "yaw";
  AlignmentFit best;
  double best_offset = options_.time_offset_s;
  const double step = 0.02;
  const int n_steps = static_cast<int>(std::floor(options_.time_offset_search_s / step + 1e-9));
  for (int k = -n_steps; k <= n_steps; ++k) {
    const double offset = options_.time_offset_s + step * k;
    std::vector<Eigen::Vector3d> world, geo;
    for (const auto& b : buffer_) {
      const auto s = ctx.PredictState(b.stamp_ns + core::FromSeconds(offset));
      if (!s) continue;
      world.push_back(s->T_world_body * b.p_body_antenna);
      geo.push_back(b.p_geo);
    }
    const AlignmentFit fit = FitAlignment(world, geo, yaw_only);
    if (fit.valid && (!best.valid || fit.rms_m < best.rms_m)) {
      best = fit;
      best_offset = offset;
    }
  }
  if (!best.valid) return;  // collinear so far: wait for a turn
  if (best.rms_m > options_.alignment_max_rms_m) {
    ctx.log().Warn("gnss: alignment fit RMS " + std::to_string(best.rms_m) +
                   " m > gnss.alignment_max_rms_m; dropping the oldest fix and waiting");
    buffer_.erase(buffer_.begin());
    return;
  }
  GeoAlignment a;
  a.yaw_only = yaw_only;
  a.T_geo_world = best.T_geo_world;
  a.time_offset_s = best_offset;
  a.estimate_time_offset = options_.estimate_time_offset;
  const double n = static_cast<double>(buffer_.size());
  a.translation_sigma_m = std::max(best.rms_m, options_.min_sigma_m) / std::sqrt(n);
  a.rotation_sigma_rad = a.translation_sigma_m / std::max(spread, 1.0);
  std::ostringstream s;
  s << "gnss: aligned world to geo-frame (" << (yaw_only ? "yaw" : "full") << ") from "
    << buffer_.size() << " fixes over " << spread << " m, RMS " << best.rms_m << " m, clock offset "
    << best_offset << " s";
  ctx.log().Info(s.str());
  ctx.SetGeoAlignment(a);
  for (const auto& b : buffer_) {
    ctx.Add(b);
    counts_.Add("accepted");
  }
  counts_.Set("aligned", 1.0);
  buffer_.clear();
}

core::Counters GnssFrontend::Diagnostics() const { return counts_; }

}  // namespace fieldslam::frontends::gnss
