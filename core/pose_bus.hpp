#pragma once
/// The PoseBus: where the backend publishes every keyframe's optimized pose and mappers (or an
/// embedding program) read them.
///
/// Each publication is a batch of KeyframePose updates from one solve. A keyframe's `revision`
/// starts at 0 and grows by one each time a solve moves it again (a loop or GNSS correction
/// that moves past keyframes publishes a new revision of each). Readers have two ways in:
///   - Latest(): an immutable snapshot of every keyframe's newest revision; a reader holding it
///     sees one consistent state while the backend goes on.
///   - Subscribe(): a mailbox of pending updates. Publishing merges into each mailbox (newest
///     revision per keyframe wins) under a short lock, so a slow subscriber never blocks the
///     publisher and its mailbox never holds more than one entry per keyframe.
/// Thread-safe: one publisher and any number of readers on any threads.

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::core {

/// One keyframe's optimized pose as published.
struct KeyframePose {
  std::int64_t id = 0;     ///< Keyframe id, increasing with time, never reused.
  Timestamp stamp_ns = 0;  ///< Keyframe time, ns.
  SE3 T_world_body;        ///< Optimized pose.
  /// Marginal covariance of [dt (m), dphi (rad)] when the backend computed it, else zero.
  Matrix6d covariance = Matrix6d::Zero();
  int revision = 0;    ///< 0 at first publication, +1 per later correction.
  bool final = false;  ///< True when the keyframe left the window (no more online changes).
};

/// Every keyframe's newest revision at one moment.
struct PoseSnapshot {
  std::uint64_t sequence = 0;                  ///< Number of publications it includes.
  std::map<std::int64_t, KeyframePose> poses;  ///< By keyframe id.
};

/// A subscriber's mailbox (obtained from PoseBus::Subscribe).
class PoseSubscription {
 public:
  /// Takes every pending update (newest revision per keyframe, by id); empty when none.
  std::vector<KeyframePose> Poll();
  /// Like Poll, but waits up to `timeout` for an update; empty on timeout or when closed.
  std::vector<KeyframePose> Wait(std::chrono::milliseconds timeout);
  /// True once the bus was closed and the mailbox is empty.
  bool Done() const;

 private:
  friend class PoseBus;
  void Merge(const std::vector<KeyframePose>& batch);
  void Close();

  mutable std::mutex mutex_;
  std::condition_variable ready_;
  std::map<std::int64_t, KeyframePose> pending_;
  bool closed_ = false;
};

/// The bus itself (owned by the estimator; readers hold shared pointers to what it hands out).
class PoseBus {
 public:
  /// Publishes one solve's updates; assigns nothing (callers set id/revision).
  void Publish(const std::vector<KeyframePose>& batch);
  /// The newest consistent snapshot (never null).
  std::shared_ptr<const PoseSnapshot> Latest() const;
  /// A new mailbox; it receives every publication from now on.
  std::shared_ptr<PoseSubscription> Subscribe();
  /// Ends the stream: waiting subscribers wake up and see Done() once drained.
  void Close();

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const PoseSnapshot> latest_ = std::make_shared<PoseSnapshot>();
  std::vector<std::weak_ptr<PoseSubscription>> subscribers_;
  bool closed_ = false;
};

}  // namespace fieldslam::core
