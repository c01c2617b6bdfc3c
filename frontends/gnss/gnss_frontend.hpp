#pragma once
/// The GNSS frontend: fixes to geo-frame positions with covariance for the graph.
///
/// Per fix, in order:
///   1. sanity: non-finite values, no-fix status, absurd or too poor reported accuracy, and
///      stamps not after the previous fix are rejected with a logged reason;
///   2. geo-frame: WGS84 fixes become ENU at an origin chosen from gnss.origin_min_fixes early
///      fixes that agree with each other (origin_selector.hpp); the held fixes that disagree
///      are rejected; pre-converted local fixes are used as they are;
///   3. a jump test against the previous accepted fix (max_speed_mps), before the alignment;
///   4. before the world-to-geo alignment is known, fixes are buffered until they spread over
///      alignment_min_travel_m; the alignment (yaw-only in a gravity-aligned world, else full)
///      is fitted in closed form (geo_alignment.hpp), optionally with a grid search of the
///      clock offset, handed to the estimator, and the buffered fixes follow as constraints;
///   5. after that, a chi-square gate on the innovation against the predicted position. The
///      prediction's sigma grows in quadrature with the time since the last accepted fix
///      (gate_sigma_growth_mps) and the distance travelled since (gate_drift_fraction).
///      Rejected fixes are held while they agree with each other (no jump faster than
///      max_speed_mps: the prediction drifted, not the receiver); reacquire_after_rejections
///      of them re-acquire: they are accepted, and until the estimate has caught
///      up the gate tests each fix's innovation against the previous accepted one's. A held
///      run that breaks is rejected then.
/// Every fix ends up counted once as accepted or rejected (diagnostics: fixes, accepted,
/// rejected, reacquired; the log has one line per rejection and per re-acquisition).
/// Covariance: diag(h^2, h^2, v^2) from the reported accuracies (scaled, floored) or the
/// configured defaults when a fix reports none.

#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "frontends/api/frontend.hpp"
#include "frontends/api/frontend_registry.hpp"
#include "frontends/gnss/gnss_options.hpp"
#include "frontends/gnss/origin_selector.hpp"

namespace fieldslam::frontends::gnss {

/// GNSS fixes -> PositionConstraints, with alignment and gating.
class GnssFrontend final : public Frontend {
 public:
  explicit GnssFrontend(const GnssOptions& options);

  std::string name() const override { return "gnss"; }
  void Consume(const core::Measurement& m, EstimatorContext& ctx) override;
  core::Counters Diagnostics() const override;
  /// Rejects a held run the data ended in.
  void Finish(EstimatorContext& ctx) override;

  /// The fix as a constraint in the geo-frame (after step 2), or nullopt with `reason` set; a
  /// WGS84 fix before the origin is chosen is at p_geo = 0 (only its checks and covariance).
  std::optional<core::PositionConstraint> ToConstraint(const core::GnssFix& fix,
                                                       std::string* reason);

 private:
  /// A fix that failed the gate, held as a re-acquisition candidate.
  struct Held {
    core::PositionConstraint c;
    Eigen::Vector3d innovation;  // fix minus prediction, m (geo-frame)
    std::string why;             // the gate's reason, logged if the run is rejected
  };
  /// The gate's verdict on one fix.
  struct GateResult {
    bool pass = true;
    double d2 = 0.0;
    double sigma_m = 0.0;  // the prediction's sigma it was gated with, m
    double d2_base = 0.0;  // the chi-square with the sigma right after a fix
    Eigen::Vector3d innovation = Eigen::Vector3d::Zero();  // fix minus prediction, m
  };

  void ChooseOrigin(const core::GnssFix& fix, EstimatorContext& ctx);
  void Process(const core::GnssFix& fix, EstimatorContext& ctx);
  void HandleBeforeAlignment(const core::PositionConstraint& c, EstimatorContext& ctx);
  void HandleAligned(const core::PositionConstraint& c, EstimatorContext& ctx);
  GateResult Gate(const core::PositionConstraint& c, EstimatorContext& ctx,
                  const GeoAlignment& alignment) const;
  double PredictionSigma(const core::PositionConstraint& c) const;
  void Hold(const core::PositionConstraint& c, const GateResult& g, EstimatorContext& ctx);
  void RejectHeld(EstimatorContext& ctx, const std::string& why);
  void Accept(const core::PositionConstraint& c, EstimatorContext& ctx);
  void Reject(core::Timestamp stamp, const std::string& why, EstimatorContext& ctx);

  GnssOptions options_;
  OriginSelector origin_selector_;
  std::optional<core::LocalEnuFrame> enu_;
  std::optional<core::PositionConstraint> last_accepted_;
  std::optional<core::Timestamp> last_stamp_;
  std::vector<core::PositionConstraint> buffer_;  // waiting for the alignment
  std::vector<Held> held_;                        // consecutive gate rejections
  /// After a re-acquisition: the innovation of the last accepted fix, which the next is gated
  /// against until a fix passes the plain gate again.
  std::optional<Eigen::Vector3d> tracked_offset_;
  core::Counters counts_;
};

/// The gnss frontend as a module: name, config sections, factory (registered in
/// frontends/builtin_frontends.cpp).
FrontendModule Module();

}  // namespace fieldslam::frontends::gnss
