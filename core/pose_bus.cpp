#include "core/pose_bus.hpp"

namespace fieldslam::core {

namespace {
std::vector<KeyframePose> Drain(std::map<std::int64_t, KeyframePose>& pending) {
  std::vector<KeyframePose> out;
  out.reserve(pending.size());
  for (auto& [id, pose] : pending) out.push_back(pose);
  pending.clear();
  return out;
}
}  // namespace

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
      if (it == pending_.end() || it->second.revision <= pose.revision) pending_[pose.id] = pose;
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
  std::vector<std::shared_ptr<PoseSubscription>> live;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto next = std::make_shared<PoseSnapshot>(*latest_);
    next->sequence += 1;
    for (const KeyframePose& pose : batch) next->poses[pose.id] = pose;
    latest_ = std::move(next);
    std::vector<std::weak_ptr<PoseSubscription>> kept;
    for (auto& weak : subscribers_) {
      if (auto s = weak.lock()) {
        live.push_back(s);
        kept.push_back(weak);
      }
    }
    subscribers_.swap(kept);
  }
  // Mailboxes are merged outside the bus lock: a reader busy in Poll() delays only itself.
  for (auto& s : live) s->Merge(batch);
}

std::shared_ptr<const PoseSnapshot> PoseBus::Latest() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return latest_;
}

std::shared_ptr<PoseSubscription> PoseBus::Subscribe() {
  auto s = std::make_shared<PoseSubscription>();
  std::lock_guard<std::mutex> lock(mutex_);
  if (closed_) s->Close();
  subscribers_.push_back(s);
  return s;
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
