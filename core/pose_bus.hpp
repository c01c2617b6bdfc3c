#pragma once
/// The PoseBus: where the backend publishes every keyframe's optimized pose and mappers (or an
/// embedding program) read them.
///
/// Each publication is a batch of KeyframePose updates from one solve. A keyframe's `revision`
/// starts at 0 and grows by one each time a solve moves it again (a loop or GNSS correction
/// that moves past keyframes publishes a new revision of each). Readers have two ways in:
///   - Latest(): an immutable snapshot of every keyframe's newest revision; a reader holding it
///     sees one consistent state while the backend goes on. Snapshots share the poses a
///     publication leaves alone (PoseSnapshot), so a publication costs what its batch touches,
///     not the length of the run.
///   - Subscribe(): a mailbox of pending updates. Publishing merges into each mailbox (newest
///     revision per keyframe wins) under a short lock, so a slow subscriber never blocks the
///     publisher and its mailbox never holds more than one entry per keyframe.
/// Thread-safe: publishers and readers on any threads; publications apply one at a time.

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::core {

/// One keyframe's optimized pose as published.
struct KeyframePose {
  std::int64_t id = 0;     ///< Keyframe id (>= 0), increasing with time, never reused.
  Timestamp stamp_ns = 0;  ///< Keyframe time, ns.
  SE3 T_world_body;        ///< Optimized pose.
  /// Marginal covariance of [dt (m), dphi (rad)] when the backend computed it, else zero.
  Matrix6d covariance = Matrix6d::Zero();
  int revision = 0;  ///< 0 at first publication, +1 per later correction.
  /// True once the keyframe left the window: from then on only the global graph moves it
  /// (a loop closure or GNSS correction publishes a new revision, still final).
  bool final = false;
};

namespace pose_bus_detail {
struct Leaf;
}  // namespace pose_bus_detail

/// Every keyframe's newest revision at one moment; immutable once Latest() hands it out.
///
/// Stored as a persistent radix tree over keyframe ids: leaves of 8 consecutive ids under inner
/// nodes of 32 children. A snapshot shares with the one before it every node the publication
/// between them did not touch, so publishing a batch copies only the leaves of the batch's
/// keyframes and one node per level above them (3 levels hold 262,144 keyframes): the cost does
/// not follow the number of keyframes. Any id >= 0 works; ids far apart each cost a leaf.
class PoseSnapshot {
 public:
  /// Forward iterator over the poses by increasing id; valid while the snapshot lives.
  class Iterator {
   public:
    using iterator_category = std::forward_iterator_tag;
    using value_type = KeyframePose;
    using difference_type = std::ptrdiff_t;
    using pointer = const KeyframePose*;
    using reference = const KeyframePose&;

    Iterator() = default;
    reference operator*() const;
    pointer operator->() const { return &**this; }
    Iterator& operator++();
    Iterator operator++(int) {
      Iterator before = *this;
      ++*this;
      return before;
    }
    bool operator==(const Iterator& o) const { return leaf_ == o.leaf_ && slot_ == o.slot_; }
    bool operator!=(const Iterator& o) const { return !(*this == o); }

   private:
    friend class PoseSnapshot;
    const PoseSnapshot* snapshot_ = nullptr;
    const pose_bus_detail::Leaf* leaf_ = nullptr;  // null at the end
    int slot_ = 0;
  };

  /// An empty snapshot (sequence 0).
  PoseSnapshot() = default;

  /// Number of publications it includes.
  std::uint64_t sequence() const { return sequence_; }
  /// Number of keyframes in it.
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  /// The newest revision of keyframe `id`, or null when the snapshot has none (or id < 0).
  /// The pointer stays valid while the snapshot lives.
  const KeyframePose* Find(std::int64_t id) const;
  /// Every pose by increasing id.
  Iterator begin() const;
  Iterator end() const { return Iterator(); }

 private:
  friend class PoseBus;
  // First leaf holding ids >= `first` (a leaf boundary), null when none.
  const pose_bus_detail::Leaf* LeafAtOrAfter(std::uint64_t first) const;

  std::uint64_t sequence_ = 0;
  std::size_t size_ = 0;
  int height_ = 0;                    // inner levels above the leaves
  std::shared_ptr<const void> root_;  // a Leaf at height 0, else an inner node; null when empty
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
  /// Publishes one solve's updates; assigns nothing (callers set id/revision). A pose replaces
  /// the bus's pose of its keyframe unless that one has a newer revision (within a batch, the
  /// later of equal revisions wins). Throws core::Error (invalid argument) for a negative id,
  /// before publishing any of the batch.
  void Publish(const std::vector<KeyframePose>& batch);
  /// The newest consistent snapshot (never null).
  std::shared_ptr<const PoseSnapshot> Latest() const;
  /// A new mailbox; it receives every publication from now on.
  std::shared_ptr<PoseSubscription> Subscribe();
  /// Number of mailboxes someone still holds; a released one is forgotten.
  std::size_t SubscriberCount() const;
  /// Ends the stream: waiting subscribers wake up and see Done() once drained.
  void Close();

 private:
  // Taken first by Publish: building the next snapshot and merging mailboxes happen outside
  // mutex_, so Latest() never waits for a publication's work.
  std::mutex publish_mutex_;
  std::vector<std::shared_ptr<PoseSubscription>> live_;  // Publish's scratch, publish_mutex_
  mutable std::mutex mutex_;
  std::shared_ptr<const PoseSnapshot> latest_ = std::make_shared<PoseSnapshot>();
  mutable std::vector<std::weak_ptr<PoseSubscription>> subscribers_;
  bool closed_ = false;
};

}  // namespace fieldslam::core
