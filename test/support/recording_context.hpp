#pragma once
/// An estimator stand-in for frontend tests: it records what a frontend hands over (keyframe
/// proposals, frame poses, relative poses, log lines). The motion model is `predict` (none by
/// default), GravityAligned() is `gravity_aligned`; positions, the geo alignment (which
/// CurrentGeoAlignment then returns) and the geo origin are recorded as well.

#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <vector>

#include "core/logger.hpp"
#include "frontends/api/frontend.hpp"

namespace fieldslam::test {

class RecordingContext : public frontends::EstimatorContext {
 public:
  std::function<std::optional<core::NavState>(core::Timestamp)> predict;
  bool gravity_aligned = false;
  std::vector<core::Timestamp> proposals;
  std::map<core::Timestamp, core::SE3> frames;
  std::vector<core::RelativePoseConstraint> relative;
  bool wants_data = false;                          // WantsKeyframeData()
  std::vector<core::KeyframeData> data;             // what AttachKeyframeData got
  std::vector<core::PositionConstraint> positions;  // positions handed to Add, in order
  std::vector<frontends::GeoAlignment> alignments;  // SetGeoAlignment, in order
  std::optional<core::Geodetic> origin;             // SetGeoOrigin
  std::shared_ptr<core::MemoryLogger> logger = std::make_shared<core::MemoryLogger>();

  std::optional<core::NavState> PredictState(core::Timestamp stamp) const override {
    return predict ? predict(stamp) : std::nullopt;
  }
  bool GravityAligned() const override { return gravity_aligned; }
  void ProposeKeyframe(core::Timestamp stamp) override { proposals.push_back(stamp); }
  void ReportFramePose(core::Timestamp stamp, const core::SE3& T) override { frames[stamp] = T; }
  void Add(const core::GraphConstraint& c) override {
    if (const auto* r = std::get_if<core::RelativePoseConstraint>(&c)) relative.push_back(*r);
    if (const auto* p = std::get_if<core::PositionConstraint>(&c)) positions.push_back(*p);
  }
  bool WantsKeyframeData() const override { return wants_data; }
  void AttachKeyframeData(core::KeyframeData d) override { data.push_back(std::move(d)); }
  void SetGeoAlignment(const frontends::GeoAlignment& a) override { alignments.push_back(a); }
  std::optional<frontends::GeoAlignment> CurrentGeoAlignment() const override {
    if (alignments.empty()) return std::nullopt;
    return alignments.back();
  }
  void SetGeoOrigin(const core::Geodetic& g) override { origin = g; }
  core::Logger& log() override { return *logger; }
};

}  // namespace fieldslam::test
