#pragma once
/// What every mapper shares: the newest pose of each keyframe and the checks on incoming data.
/// A derived mapper keeps its own per-keyframe payload (body frame) and asks PoseOf(id) when it
/// places it.

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "mappers/mapper.hpp"

namespace fieldslam::mappers {

/// Mapper base: pose bookkeeping and data validation.
class AnchoredMapper : public Mapper {
 public:
  explicit AnchoredMapper(core::LoggerPtr logger) : logger_(std::move(logger)) {}

  /// Keeps the newest revision per keyframe (any revision may be the first seen: the
  /// subscription merges); non-finite poses are warned about and ignored.
  void UpdatePoses(const std::vector<core::KeyframePose>& poses) override;
  core::Counters Diagnostics() const override { return counts_; }

 protected:
  /// The newest pose of keyframe `id`, or nullptr.
  const core::KeyframePose* PoseOf(std::int64_t id) const;
  /// The data's finite points (body frame); nullopt, with a warning, when there are none.
  std::optional<std::vector<Eigen::Vector3f>> CleanPoints(const core::KeyframeData& data);
  /// Warns (once per mapper and kind) and counts `kind`.
  void Warn(const std::string& kind, const std::string& message);
  /// Warns about the stored keyframes that never got a pose (their data is not placed).
  void WarnUnplaced(std::size_t unplaced);
  /// Counts (and says once) the poses of keyframes without data (`with_data`: ids with data).
  void CountPosesWithoutData(const std::set<std::int64_t>& with_data);
  /// Called after poses changed (ids that got a new revision).
  virtual void OnPosesChanged(const std::vector<std::int64_t>& ids) { (void)ids; }

  core::LoggerPtr logger_;
  core::Counters counts_;

 private:
  std::map<std::int64_t, core::KeyframePose> poses_;
  std::map<std::string, bool> warned_;
};

}  // namespace fieldslam::mappers
