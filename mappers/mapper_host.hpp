#pragma once
/// Runs the mappers off the estimator's thread.
///
/// The estimator hands keyframe data to Accept (its thread; a bounded queue: when it is full,
/// Accept waits for room, or with when_full "drop" drops the item and counts it). Serve (the mapper
/// thread, started by the application: the library starts no threads) takes the queued data and the
/// PoseBus updates and feeds the mappers until Close() and the bus are done. WriteLayers then
/// places everything with the final poses. Diagnostics report the items dropped, the deepest queue
/// and the longest wait of an item (the mappers' lag behind the estimator).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/counters.hpp"
#include "mappers/mapper.hpp"

namespace fieldslam::mappers {

/// Which mappers run and how they are fed (`mapping:` section).
struct MappingOptions {
  std::vector<std::string> mappers;  ///< Mapper names (registry); empty: none.
  int queue_size = 512;              ///< Keyframes queued for the mappers at most.
  std::string when_full = "wait";    ///< A full queue makes the estimator wait, or drops new data.

  void Visit(core::ConfigVisitor& v) {
    v.Field(
        "mappers", mappers,
        core::Spec("",
                   "mappers to run on the optimized keyframes (point_map, water, semantic); each "
                   "reads its own section"));
    v.Field("queue_size", queue_size,
            core::Spec(
                "keyframes",
                "keyframe data (and camera images) waiting for the mappers at most (then when_full "
                "decides)")
                .Min(1));
    v.Field("when_full", when_full,
            core::Spec("",
                       "a full queue makes the estimator wait for the mappers (every keyframe "
                       "reaches the layers, and a dataset gives the same layers however busy "
                       "the machine) or drops the new keyframe's data (live use: the "
                       "sensor-rate path never waits; the drops are counted)")
                .Choices({"wait", "drop"}));
  }
};

/// The mappers, their queue and their subscription.
class MapperHost final : public core::KeyframeDataSink {
 public:
  /// Subscribes to `bus` now (every publication from here on reaches the mappers).
  MapperHost(const MappingOptions& options, std::vector<std::unique_ptr<Mapper>> mappers,
             core::PoseBus& bus, core::LoggerPtr logger = core::NullLogger());

  /// Queues one keyframe's data (estimator thread; returns at once, unless the queue is full
  /// and when_full is "wait").
  void Accept(core::KeyframeData data) override;
  /// Queues one camera image (a LabelImage or ColorImage measurement) for the mappers that
  /// take images, behind the keyframe data queued before it (the pushing thread; returns at
  /// once when no mapper takes images; waits or drops like Accept when the queue is full:
  /// images and keyframes share mapping.queue_size).
  void AcceptImage(const core::Measurement& image);
  /// True when a mapper takes camera images.
  bool wants_images() const { return wants_images_; }
  /// Feeds the mappers until Close() was called and the queue is empty.
  void Serve();
  /// Feeds what is waiting now and returns (for single-threaded use and tests).
  void Drain();
  /// No more data will come: Serve returns once the rest is fed, and Accept stops waiting.
  void Close();
  /// Places and writes every mapper's layers with the newest poses: after Serve returned (the
  /// final layers), or while it runs (a snapshot; it waits for the feeding round under way).
  std::vector<LayerOutput> WriteLayers(const LayerContext& ctx);
  /// Counts the feeding rounds that gave the mappers new data or pose revisions (the layers
  /// changed); starts at 0.
  std::uint64_t revision() const;
  /// Blocks until revision() exceeds `seen`, Close() was called, or `timeout` passed; returns
  /// revision().
  std::uint64_t WaitForRevision(std::uint64_t seen, std::chrono::milliseconds timeout) const;
  /// Counters: "mapping" (queued, dropped, max_queue_depth, max_lag_ms) and one per mapper.
  core::ModuleCounters Diagnostics() const;
  /// The mappers (for tests and embedding programs), in config order.
  const std::vector<std::unique_ptr<Mapper>>& mappers() const { return mappers_; }

 private:
  using Clock = std::chrono::steady_clock;
  struct Item {
    core::KeyframeData data;
    Clock::time_point queued;
    std::optional<core::Measurement> image;  // an image instead of keyframe data
  };
  // Queues an item (Accept, AcceptImage); false when it was dropped for the first time.
  bool Queue(Item item);
  // One round: poses first (data may refer to them), then data, then the mappers' own work.
  bool FeedOnce();

  MappingOptions options_;
  std::vector<std::unique_ptr<Mapper>> mappers_;
  std::shared_ptr<core::PoseSubscription> subscription_;
  core::LoggerPtr logger_;
  bool wants_images_ = false;
  std::mutex feed_mutex_;  // one thread at a time calls the mappers (feeding or writing)
  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;  // revision_ grew, or closed
  std::uint64_t revision_ = 0;               // guarded by mutex_
  std::condition_variable ready_;
  std::condition_variable space_;  // the queue was emptied (when_full: wait)
  std::deque<Item> queue_;
  bool closed_ = false;
  bool warned_drop_ = false;        // a keyframe was dropped
  bool warned_image_drop_ = false;  // an image was dropped
  core::Counters counts_;           // guarded by mutex_
};

}  // namespace fieldslam::mappers
