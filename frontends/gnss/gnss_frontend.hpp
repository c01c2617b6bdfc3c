#pragma once
/// The GNSS frontend: fixes to geo-frame positions with covariance for the graph.
///
/// Per fix, in order:
///   1. sanity: non-finite values, no-fix status, absurd or too poor reported accuracy, and
///      stamps not after the previous fix are rejected with a logged reason;
///   2. geo-frame: WGS84 fixes become ENU at the first good fix (GeographicLib LocalCartesian,
///      core/geodesy.hpp); pre-converted local fixes are used as they are;
///   3. a jump test against the previous accepted fix (max_speed_mps);
///   4. before the world-to-geo alignment is known, fixes are buffered until they spread over
///      alignment_min_travel_m; the alignment (yaw-only in a gravity-aligned world, else full)
///      is fitted in closed form (geo_alignment.hpp), optionally with a grid search of the
///      clock offset, handed to the estimator, and the buffered fixes follow as constraints;
///   5. after that, a chi-square gate on the innovation against the predicted position, with
///      the prediction's uncertainty growing during outages; a run of mutually consistent
///      rejected fixes re-acquires (the prediction was what drifted).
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

namespace fieldslam::frontends::gnss {

/// GNSS fixes -> PositionConstraints, with alignment and gating.
class GnssFrontend final : public Frontend {
 public:
  explicit GnssFrontend(const GnssOptions& options);

  std::string name() const override { return "gnss"; }
  void Consume(const core::Measurement& m, EstimatorContext& ctx) override;
  core::Counters Diagnostics() const override;

  /// The fix as a constraint in the geo-frame (after step 2), or nullopt with `reason` set.
  std::optional<core::PositionConstraint> ToConstraint(const core::GnssFix& fix,
                                                       std::string* reason);

 private:
  void HandleBeforeAlignment(const core::PositionConstraint& c, EstimatorContext& ctx);
  bool PassesGate(const core::PositionConstraint& c, EstimatorContext& ctx,
                  const GeoAlignment& alignment, double* d2);
  void Reject(const core::PositionConstraint* c, core::Timestamp stamp, const std::string& why,
              EstimatorContext& ctx);

  GnssOptions options_;
  std::optional<core::LocalEnuFrame> enu_;
  std::optional<core::PositionConstraint> last_accepted_;
  std::optional<core::Timestamp> last_stamp_;
  std::vector<core::PositionConstraint> buffer_;        // waiting for the alignment
  std::vector<core::PositionConstraint> rejected_run_;  // consecutive gate rejections
  core::Counters counts_;
};

/// The gnss frontend as a module: name, config sections, factory (registered in
/// frontends/builtin_frontends.cpp).
FrontendModule Module();

}  // namespace fieldslam::frontends::gnss
