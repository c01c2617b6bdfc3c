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

GnssFrontend::GnssFrontend(const GnssOptions& options)
    : options_(options), origin_selector_(options.origin_min_fixes, options.max_speed_mps) {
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
    c.p_geo = enu_ ? enu_->ToEnu(g) : Eigen::Vector3d::Zero();
  }
  double h = h_in > 0.0 ? h_in * options_.accuracy_scale : options_.default_horizontal_sigma_m;
  double v = v_in > 0.0 ? v_in * options_.accuracy_scale
                        : (h_in > 0.0 ? 1.5 * h : options_.default_vertical_sigma_m);
  h = std::max(h, options_.min_sigma_m);
  v = std::max(v, options_.min_sigma_m);
  c.covariance = Eigen::Vector3d(h * h, h * h, v * v).asDiagonal();
  return c;
}

void GnssFrontend::Reject(core::Timestamp stamp, const std::string& why, EstimatorContext& ctx) {
  counts_.Add("rejected");
  ctx.log().Warn("gnss: fix at t=" + core::FormatSeconds(stamp) + " s rejected: " + why);
}

void GnssFrontend::Accept(const core::PositionConstraint& c, EstimatorContext& ctx) {
  last_accepted_ = c;
  counts_.Add("accepted");
  ctx.Add(c);
}

void GnssFrontend::Consume(const core::Measurement& m, EstimatorContext& ctx) {
  const auto* fix = std::get_if<core::GnssFix>(&m);
  if (fix == nullptr) return;
  counts_.Add("fixes");
  if (last_stamp_ && fix->stamp_ns <= *last_stamp_) {
    Reject(fix->stamp_ns,
           "stamp not after the previous fix (t=" + core::FormatSeconds(*last_stamp_) + " s)", ctx);
    return;
  }
  std::string reason;
  if (!ToConstraint(*fix, &reason)) {  // sanity only: the origin may not be chosen yet
    Reject(fix->stamp_ns, reason, ctx);
    return;
  }
  last_stamp_ = fix->stamp_ns;
  if (!fix->local && !enu_) {
    ChooseOrigin(*fix, ctx);
    return;
  }
  Process(*fix, ctx);
}

void GnssFrontend::ChooseOrigin(const core::GnssFix& fix, EstimatorContext& ctx) {
  std::string unused;
  const auto c = ToConstraint(fix, &unused);
  const double sigma = std::sqrt(c->covariance.trace() / 3.0);
  std::vector<core::GnssFix> dropped;
  const auto choice = origin_selector_.Add(fix, sigma, &dropped);
  for (const auto& d : dropped)
    Reject(d.stamp_ns,
           "no " + std::to_string(options_.origin_min_fixes) +
               " agreeing fixes around it to choose the ENU origin from",
           ctx);
  if (!choice) return;
  enu_.emplace(choice->origin);
  ctx.SetGeoOrigin(choice->origin);
  ctx.log().Info("gnss: ENU origin at the fix of t=" +
                 core::FormatSeconds(choice->consistent.front().stamp_ns) + " s, the earliest of " +
                 std::to_string(choice->consistent.size()) + " agreeing fixes");
  // Both lists in time order, merged: each fix is accepted or rejected in the order it came.
  std::size_t i = 0, j = 0;
  while (i < choice->consistent.size() || j < choice->rejected.size()) {
    const bool take_rejected = j < choice->rejected.size() &&
                               (i == choice->consistent.size() ||
                                choice->rejected[j].stamp_ns < choice->consistent[i].stamp_ns);
    if (take_rejected) {
      Reject(choice->rejected[j++].stamp_ns,
             "disagrees with the fixes the ENU origin was chosen from", ctx);
    } else {
      Process(choice->consistent[i++], ctx);
    }
  }
}

void GnssFrontend::Process(const core::GnssFix& fix, EstimatorContext& ctx) {
  std::string reason;
  auto c = ToConstraint(fix, &reason);
  if (!c) {
    Reject(fix.stamp_ns, reason, ctx);
    return;
  }
  if (!ctx.CurrentGeoAlignment()) {
    if (last_accepted_) {
      const double dt = static_cast<double>(c->stamp_ns - last_accepted_->stamp_ns) * 1e-9;
      const double jump = (c->p_geo - last_accepted_->p_geo).norm();
      const double slack =
          3.0 * std::sqrt(c->covariance.trace() + last_accepted_->covariance.trace());
      if (jump > options_.max_speed_mps * dt + slack) {
        std::ostringstream s;
        s << "jump of " << jump << " m in " << dt
          << " s from the previous fix (gnss.max_speed_mps = " << options_.max_speed_mps << ")";
        Reject(c->stamp_ns, s.str(), ctx);
        return;
      }
    }
    HandleBeforeAlignment(*c, ctx);
    return;
  }
  HandleAligned(*c, ctx);
}

void GnssFrontend::HandleAligned(const core::PositionConstraint& c, EstimatorContext& ctx) {
  const GateResult g = Gate(c, ctx, *ctx.CurrentGeoAlignment());
  if (g.pass) {
    // A fix that passes only through the grown sigma (the first after an outage) shows how far
    // the prediction drifted: the next fixes are gated against that offset until one agrees
    // with the prediction itself.
    if (g.d2_base > options_.gate_chi2) {
      tracked_offset_ = g.innovation;
    } else {
      tracked_offset_.reset();
    }
    RejectHeld(ctx, "an earlier fix of the run was rejected, a later one passed the gate");
    Accept(c, ctx);
    return;
  }
  if (tracked_offset_) {
    // Re-acquired, the estimate still catching up: the innovation moves slowly.
    const Eigen::Vector3d nu = g.innovation - *tracked_offset_;
    const double dt = static_cast<double>(c.stamp_ns - last_accepted_->stamp_ns) * 1e-9;
    const double sigma =
        std::hypot(options_.gate_prediction_sigma_m, options_.reacquire_innovation_rate_mps * dt);
    const Eigen::Matrix3d S = 2.0 * c.covariance + sigma * sigma * Eigen::Matrix3d::Identity();
    if (nu.dot(S.ldlt().solve(nu)) <= options_.gate_chi2) {
      RejectHeld(ctx, "a later fix agreed with the re-acquired ones");
      tracked_offset_ = g.innovation;
      Accept(c, ctx);
      return;
    }
  }
  Hold(c, g, ctx);
}

void GnssFrontend::Hold(const core::PositionConstraint& c, const GateResult& g,
                        EstimatorContext& ctx) {
  std::ostringstream why;
  why << "innovation chi-square " << g.d2 << " > gnss.gate_chi2 = " << options_.gate_chi2
      << " (innovation " << g.innovation.norm() << " m, prediction sigma " << g.sigma_m << " m)";
  if (!held_.empty()) {
    // A run agrees when its fixes form a possible track (no jump faster than max_speed_mps):
    // the receiver is consistent, the prediction is what drifted or ran away.
    const Held& prev = held_.back();
    const double dt = static_cast<double>(c.stamp_ns - prev.c.stamp_ns) * 1e-9;
    const double slack = 3.0 * std::sqrt(c.covariance.trace() + prev.c.covariance.trace());
    if ((c.p_geo - prev.c.p_geo).norm() > options_.max_speed_mps * dt + slack)
      RejectHeld(ctx, "the run of fixes outside the gate broke off");
  }
  held_.push_back({c, g.innovation, why.str()});
  if (static_cast<int>(held_.size()) < options_.reacquire_after_rejections) return;
  std::ostringstream s;
  s << "gnss: re-acquired at t=" << core::FormatSeconds(c.stamp_ns) << " s: " << held_.size()
    << " consistent fixes disagreed with the prediction by " << held_.front().innovation.norm()
    << " to " << held_.back().innovation.norm() << " m (" << held_.front().why << ")";
  ctx.log().Warn(s.str());
  counts_.Add("reacquired");
  for (const Held& h : held_) Accept(h.c, ctx);
  tracked_offset_ = held_.back().innovation;
  held_.clear();
}

void GnssFrontend::RejectHeld(EstimatorContext& ctx, const std::string& why) {
  for (const Held& h : held_) Reject(h.c.stamp_ns, h.why + "; " + why, ctx);
  held_.clear();
}

void GnssFrontend::Finish(EstimatorContext& ctx) {
  RejectHeld(ctx, "the data ended before the run re-acquired");
  if (!buffer_.empty()) counts_.Add("unused_before_alignment", static_cast<double>(buffer_.size()));
  buffer_.clear();
}

double GnssFrontend::PredictionSigma(const core::PositionConstraint& c) const {
  if (!last_accepted_) return options_.gate_prediction_sigma_m;
  const double since = static_cast<double>(c.stamp_ns - last_accepted_->stamp_ns) * 1e-9;
  const double travelled = Horizontal(c.p_geo, last_accepted_->p_geo);
  const double growth = options_.gate_sigma_growth_mps * since;
  const double drift = options_.gate_drift_fraction * travelled;
  return std::sqrt(options_.gate_prediction_sigma_m * options_.gate_prediction_sigma_m +
                   growth * growth + drift * drift);
}

GnssFrontend::GateResult GnssFrontend::Gate(const core::PositionConstraint& c,
                                            EstimatorContext& ctx,
                                            const GeoAlignment& alignment) const {
  GateResult r;
  const core::Timestamp tau = c.stamp_ns + core::FromSeconds(alignment.time_offset_s);
  const auto state = ctx.PredictState(tau);
  if (!state || options_.gate_chi2 <= 0.0) return r;
  const Eigen::Vector3d p_pred = alignment.T_geo_world * (state->T_world_body * c.p_body_antenna);
  const double sigma = PredictionSigma(c);
  r.sigma_m = sigma;
  const Eigen::Matrix3d S = c.covariance + sigma * sigma * Eigen::Matrix3d::Identity();
  r.innovation = c.p_geo - p_pred;
  r.d2 = r.innovation.dot(S.ldlt().solve(r.innovation));
  const double s0 = options_.gate_prediction_sigma_m;
  const Eigen::Matrix3d S0 = c.covariance + s0 * s0 * Eigen::Matrix3d::Identity();
  r.d2_base = r.innovation.dot(S0.ldlt().solve(r.innovation));
  r.pass = r.d2 <= options_.gate_chi2;
  return r;
}

void GnssFrontend::HandleBeforeAlignment(const core::PositionConstraint& c, EstimatorContext& ctx) {
  last_accepted_ = c;  // the jump test's reference
  std::string mode = options_.alignment;
  if (mode == "auto") mode = ctx.GravityAligned() ? "yaw" : "full";
  if (mode == "none") {
    GeoAlignment a;
    a.estimate_alignment = false;
    a.time_offset_s = options_.time_offset_s;
    a.estimate_time_offset = options_.estimate_time_offset;
    a.estimate_scale = options_.estimate_scale;
    a.scale_sigma = options_.scale_sigma;
    ctx.SetGeoAlignment(a);
    Accept(c, ctx);
    return;
  }
  buffer_.push_back(c);
  if (buffer_.size() > kMaxBuffered) {
    buffer_.erase(buffer_.begin());
    counts_.Add("unused_before_alignment");
  }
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
    counts_.Add("unused_before_alignment");
    return;
  }
  GeoAlignment a;
  a.yaw_only = yaw_only;
  a.T_geo_world = best.T_geo_world;
  a.time_offset_s = best_offset;
  a.estimate_time_offset = options_.estimate_time_offset;
  a.estimate_scale = options_.estimate_scale;
  a.scale_sigma = options_.scale_sigma;
  const double n = static_cast<double>(buffer_.size());
  a.translation_sigma_m = std::max(best.rms_m, options_.min_sigma_m) / std::sqrt(n);
  a.rotation_sigma_rad = a.translation_sigma_m / std::max(spread, 1.0);
  std::ostringstream s;
  s << "gnss: aligned world to geo-frame (" << (yaw_only ? "yaw" : "full") << ") from "
    << buffer_.size() << " fixes over " << spread << " m, RMS " << best.rms_m << " m, clock offset "
    << best_offset << " s";
  ctx.log().Info(s.str());
  ctx.SetGeoAlignment(a);
  for (const auto& b : buffer_) Accept(b, ctx);
  last_accepted_ = c;
  counts_.Set("aligned", 1.0);
  buffer_.clear();
}

core::Counters GnssFrontend::Diagnostics() const { return counts_; }

}  // namespace fieldslam::frontends::gnss
