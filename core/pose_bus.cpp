#include "core/pose_bus.hpp"

#include <algorithm>
#include <array>
#include <string>

#include "core/error.hpp"

namespace fieldslam::core {

namespace pose_bus_detail {

// Leaf and fan-out sizes by bench/core/pose_bus_bench.cpp (bench/BENCHMARK.md, "PoseBus publish
// cost"): a publication copies whole leaves, so small ones win until the levels add up. The
// PoseSnapshot comment in the header names both sizes.
constexpr int kLeafBits = 3;
constexpr int kInnerBits = 5;
constexpr int kLeafSize = 1 << kLeafBits;
constexpr int kFanout = 1 << kInnerBits;
static_assert(kLeafSize <= 64, "Leaf::present is one 64-bit word");

struct Leaf {
  std::uint64_t base = 0;     // id of slot 0
  std::uint64_t present = 0;  // bit s set: poses[s] holds keyframe base + s
  std::array<KeyframePose, kLeafSize> poses;
};

struct Inner {
  std::array<std::shared_ptr<const void>, kFanout> child;  // Leaf at height 1, else Inner
};

}  // namespace pose_bus_detail

namespace {

using pose_bus_detail::Inner;
using pose_bus_detail::kFanout;
using pose_bus_detail::kInnerBits;
using pose_bus_detail::kLeafBits;
using pose_bus_detail::kLeafSize;
using pose_bus_detail::Leaf;

// Bits of id below the children of a node at `height` (>= 1).
int ChildShift(int height) { return kLeafBits + kInnerBits * (height - 1); }

// Whether a tree of `height` has room for `id`.
bool Fits(std::uint64_t id, int height) {
  const int bits = kLeafBits + kInnerBits * height;
  return bits >= 64 || (id >> bits) == 0;
}

int ChildIndex(std::uint64_t id, int height) {
  return static_cast<int>((id >> ChildShift(height)) & (kFanout - 1));
}

int Slot(std::uint64_t id) { return static_cast<int>(id & (kLeafSize - 1)); }

// Lowest slot >= `from` present in `leaf`, or kLeafSize.
int NextSlot(const Leaf& leaf, int from) {
  if (from >= kLeafSize) return kLeafSize;
  const std::uint64_t rest = leaf.present & (~std::uint64_t{0} << from);
  return rest == 0 ? kLeafSize : __builtin_ctzll(rest);
}

using PoseRange = std::vector<const KeyframePose*>::const_iterator;

// The node replacing `node` (null: none yet) with the poses of [first, last) applied, all of
// which fall under it. Copies the node once; children no pose falls under stay shared.
std::shared_ptr<const void> Update(const std::shared_ptr<const void>& node, int height,
                                   std::uint64_t base, PoseRange first, PoseRange last,
                                   std::size_t& added) {
  if (height == 0) {
    auto leaf = node ? std::make_shared<Leaf>(*static_cast<const Leaf*>(node.get()))
                     : std::make_shared<Leaf>();
    leaf->base = base;
    for (PoseRange it = first; it != last; ++it) {
      const KeyframePose& pose = **it;
      const int slot = Slot(static_cast<std::uint64_t>(pose.id));
      const std::uint64_t bit = std::uint64_t{1} << slot;
      if (leaf->present & bit) {
        if (leaf->poses[slot].revision > pose.revision) continue;
      } else {
        leaf->present |= bit;
        ++added;
      }
      leaf->poses[slot] = pose;
    }
    return leaf;
  }
  auto inner = node ? std::make_shared<Inner>(*static_cast<const Inner*>(node.get()))
                    : std::make_shared<Inner>();
  const int shift = ChildShift(height);
  for (PoseRange it = first; it != last;) {
    const int c = ChildIndex(static_cast<std::uint64_t>((*it)->id), height);
    PoseRange end = it;
    while (end != last && ChildIndex(static_cast<std::uint64_t>((*end)->id), height) == c) ++end;
    inner->child[c] = Update(inner->child[c], height - 1,
                             base + (static_cast<std::uint64_t>(c) << shift), it, end, added);
    it = end;
  }
  return inner;
}

// First leaf under `node` (covering ids from `base`) that holds ids >= `first`.
const Leaf* FirstLeaf(const void* node, int height, std::uint64_t base, std::uint64_t first) {
  if (height == 0) return static_cast<const Leaf*>(node);
  const int shift = ChildShift(height);
  const auto& child = static_cast<const Inner*>(node)->child;
  const int from = first > base ? static_cast<int>((first - base) >> shift) : 0;
  for (int c = from; c < kFanout; ++c) {
    if (!child[c]) continue;
    const std::uint64_t child_base = base + (static_cast<std::uint64_t>(c) << shift);
    if (const Leaf* leaf = FirstLeaf(child[c].get(), height - 1, child_base, first)) return leaf;
  }
  return nullptr;
}

void ForgetReleased(std::vector<std::weak_ptr<PoseSubscription>>& subscribers) {
  subscribers.erase(std::remove_if(subscribers.begin(), subscribers.end(),
                                   [](const auto& weak) { return weak.expired(); }),
                    subscribers.end());
}

std::vector<KeyframePose> Drain(std::map<std::int64_t, KeyframePose>& pending) {
  std::vector<KeyframePose> out;
  out.reserve(pending.size());
  for (auto& [id, pose] : pending) out.push_back(pose);
  pending.clear();
  return out;
}

}  // namespace

const KeyframePose& PoseSnapshot::Iterator::operator*() const { return leaf_->poses[slot_]; }

PoseSnapshot::Iterator& PoseSnapshot::Iterator::operator++() {
  slot_ = NextSlot(*leaf_, slot_ + 1);
  if (slot_ == kLeafSize) {
    // Leaves exist only once a pose went in and poses never leave, so a leaf is never empty.
    leaf_ = snapshot_->LeafAtOrAfter(leaf_->base + kLeafSize);
    slot_ = leaf_ ? NextSlot(*leaf_, 0) : 0;
  }
  return *this;
}

PoseSnapshot::Iterator PoseSnapshot::begin() const {
  Iterator it;
  it.snapshot_ = this;
  it.leaf_ = LeafAtOrAfter(0);
  if (it.leaf_) it.slot_ = NextSlot(*it.leaf_, 0);
  return it;
}

const Leaf* PoseSnapshot::LeafAtOrAfter(std::uint64_t first) const {
  if (!root_ || !Fits(first, height_)) return nullptr;
  return FirstLeaf(root_.get(), height_, 0, first);
}

const KeyframePose* PoseSnapshot::Find(std::int64_t id) const {
  if (id < 0 || !root_) return nullptr;
  const auto key = static_cast<std::uint64_t>(id);
  if (!Fits(key, height_)) return nullptr;
  const void* node = root_.get();
  for (int h = height_; h > 0; --h) {
    node = static_cast<const Inner*>(node)->child[ChildIndex(key, h)].get();
    if (!node) return nullptr;
  }
  const Leaf& leaf = *static_cast<const Leaf*>(node);
  const int slot = Slot(key);
  return (leaf.present >> slot) & 1 ? &leaf.poses[slot] : nullptr;
}

std::vector<KeyframePose> PoseSubscription::Poll() {
  std::lock_guard<std::mutex> lock(mutex_);
  return Drain(pending_);
}

std::vector<KeyframePose> PoseSubscription::Wait(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mutex_);
  ready_.wait_for(lock, timeout, [this] { return !pending_.empty() || closed_; });
  return Drain(pending_);
}

bool PoseSubscription::Done() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return closed_ && pending_.empty();
}

void PoseSubscription::Merge(const std::vector<KeyframePose>& batch) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const KeyframePose& pose : batch) {
      auto it = pending_.find(pose.id);
      if (it == pending_.end())
        pending_.emplace_hint(it, pose.id, pose);
      else if (it->second.revision <= pose.revision)
        it->second = pose;
    }
  }
  ready_.notify_all();
}

void PoseSubscription::Close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  ready_.notify_all();
}

void PoseBus::Publish(const std::vector<KeyframePose>& batch) {
  std::vector<const KeyframePose*> sorted;
  sorted.reserve(batch.size());
  std::uint64_t max_id = 0;
  for (const KeyframePose& pose : batch) {
    if (pose.id < 0)
      ThrowInvalidArgument("PoseBus::Publish: keyframe id " + std::to_string(pose.id) +
                           " is negative (ids start at 0)");
    sorted.push_back(&pose);
    max_id = std::max(max_id, static_cast<std::uint64_t>(pose.id));
  }
  // Stable: of two poses of one keyframe with equal revisions, the later one wins.
  const auto by_id = [](const KeyframePose* a, const KeyframePose* b) { return a->id < b->id; };
  if (!std::is_sorted(sorted.begin(), sorted.end(), by_id))
    std::stable_sort(sorted.begin(), sorted.end(), by_id);

  std::lock_guard<std::mutex> publishing(publish_mutex_);
  std::shared_ptr<const PoseSnapshot> previous;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    previous = latest_;
  }
  auto next = std::make_shared<PoseSnapshot>(*previous);
  next->sequence_ += 1;
  if (!sorted.empty()) {
    if (!next->root_) next->height_ = 0;
    while (!Fits(max_id, next->height_)) {
      if (next->root_) {
        auto top = std::make_shared<Inner>();
        top->child[0] = std::move(next->root_);
        next->root_ = std::move(top);
      }
      next->height_ += 1;
    }
    next->root_ =
        Update(next->root_, next->height_, 0, sorted.cbegin(), sorted.cend(), next->size_);
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    latest_ = std::move(next);
    for (const auto& weak : subscribers_)
      if (auto s = weak.lock()) live_.push_back(std::move(s));
    ForgetReleased(subscribers_);
  }
  // Mailboxes are merged outside the bus lock: a reader busy in Poll() delays only itself.
  for (auto& s : live_) s->Merge(batch);
  live_.clear();
  // `previous` lets go here, outside mutex_: if it was the snapshot's last holder, the nodes
  // only that snapshot had are freed without holding up Latest().
}

std::shared_ptr<const PoseSnapshot> PoseBus::Latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

std::shared_ptr<PoseSubscription> PoseBus::Subscribe() {
  auto s = std::make_shared<PoseSubscription>();
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) s->Close();
  ForgetReleased(subscribers_);
  subscribers_.push_back(s);
  return s;
}

std::size_t PoseBus::SubscriberCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  ForgetReleased(subscribers_);
  return subscribers_.size();
}

void PoseBus::Close() {
  std::vector<std::shared_ptr<PoseSubscription>> live;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    for (auto& weak : subscribers_)
      if (auto s = weak.lock()) live.push_back(s);
  }
  for (auto& s : live) s->Close();
}

}  // namespace fieldslam::core
