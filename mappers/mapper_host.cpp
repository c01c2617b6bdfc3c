#include "mappers/mapper_host.hpp"

#include <algorithm>

namespace fieldslam::mappers {

MapperHost::MapperHost(const MappingOptions& options, std::vector<std::unique_ptr<Mapper>> mappers,
                       core::PoseBus& bus, core::LoggerPtr logger)
    : options_(options),
      mappers_(std::move(mappers)),
      subscription_(bus.Subscribe()),
      logger_(std::move(logger)) {
  for (const auto& m : mappers_) wants_images_ = wants_images_ || m->WantsImages();
}

bool MapperHost::Queue(Item item) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (closed_) return true;
  counts_.Add(item.image ? "images_queued" : "queued");
  const auto full = [this] {
    return queue_.size() >= static_cast<std::size_t>(options_.queue_size);
  };
  if (full() && options_.when_full == "wait") {
    const auto t0 = Clock::now();
    space_.wait(lock, [&] { return !full() || closed_; });
    counts_.Add("waited_ms", std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    if (closed_) return true;  // the mappers stopped (an error, or the run ended)
  }
  if (full()) {
    counts_.Add(item.image ? "images_dropped" : "dropped");
    bool& warned = item.image ? warned_image_drop_ : warned_drop_;
    const bool first = !warned;
    warned = true;
    return !first;
  }
  queue_.push_back(std::move(item));
  counts_.Set("max_queue_depth", std::max(counts_.ValueOr("max_queue_depth", 0.0),
                                          static_cast<double>(queue_.size())));
  lock.unlock();
  ready_.notify_one();
  return true;
}

void MapperHost::Accept(core::KeyframeData data) {
  const std::int64_t id = data.keyframe_id;
  const core::Timestamp stamp = data.stamp_ns;
  // Logged outside the lock: the logger has locks of its own.
  if (!Queue({std::move(data), Clock::now(), std::nullopt}))
    logger_->Warn("mappers: keyframe " + std::to_string(id) +
                  " at t=" + core::FormatSeconds(stamp) +
                  " s dropped: " + std::to_string(options_.queue_size) +
                  " items already wait (mapping.queue_size); the mappers lag behind "
                  "(further drops counted in diagnostics.json; mapping.when_full: wait keeps "
                  "every keyframe)");
}

void MapperHost::AcceptImage(const core::Measurement& image) {
  if (!wants_images_) return;
  if (!Queue({core::KeyframeData{}, Clock::now(), image}))
    logger_->Warn(std::string("mappers: ") + core::KindOf(image) +
                  " image at t=" + core::FormatSeconds(core::StampOf(image)) +
                  " s dropped: " + std::to_string(options_.queue_size) +
                  " items already wait (mapping.queue_size; further drops counted in "
                  "diagnostics.json)");
}

bool MapperHost::FeedOnce() {
  std::lock_guard<std::mutex> feeding(feed_mutex_);
  const std::vector<core::KeyframePose> poses = subscription_->Poll();
  if (!poses.empty())
    for (auto& m : mappers_) m->UpdatePoses(poses);
  std::deque<Item> items;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    items.swap(queue_);
  }
  space_.notify_all();
  const auto now = Clock::now();
  double lag_ms = 0.0;
  std::size_t keyframes = 0;
  for (Item& item : items) {
    lag_ms = std::max(lag_ms, std::chrono::duration<double, std::milli>(now - item.queued).count());
    if (item.image) {
      for (auto& m : mappers_)
        if (m->WantsImages()) m->AddImage(*item.image);
      continue;
    }
    ++keyframes;
    // Deskewed into the body frame once, here, for every mapper.
    if (!item.data.points_body && item.data.scan)
      item.data.points_body =
          std::make_shared<const std::vector<Eigen::Vector3f>>(core::BodyPoints(item.data));
    for (auto& m : mappers_) m->AddKeyframeData(item.data);
  }
  if (!items.empty()) {
    std::lock_guard<std::mutex> lock(mutex_);
    counts_.Add("fed", static_cast<double>(keyframes));
    counts_.Set("max_lag_ms", std::max(counts_.ValueOr("max_lag_ms", 0.0), lag_ms));
  }
  for (auto& m : mappers_) m->Process();
  const bool changed = !poses.empty() || !items.empty();
  if (changed) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      ++revision_;
    }
    changed_.notify_all();
  }
  return changed;
}

void MapperHost::Serve() {
  for (;;) {
    FeedOnce();
    std::unique_lock<std::mutex> lock(mutex_);
    // Closed and drained: done. The bus need not be closed (a run that failed never closes
    // it); revisions published later are taken by WriteLayers.
    if (closed_ && queue_.empty()) break;
    ready_.wait_for(lock, std::chrono::milliseconds(20),
                    [this] { return !queue_.empty() || closed_; });
  }
  FeedOnce();  // the revisions published with the end of the data
}

void MapperHost::Drain() { FeedOnce(); }

void MapperHost::Close() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
  }
  ready_.notify_all();
  space_.notify_all();
  changed_.notify_all();
}

std::uint64_t MapperHost::revision() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return revision_;
}

std::uint64_t MapperHost::WaitForRevision(std::uint64_t seen,
                                          std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, timeout, [&] { return revision_ > seen || closed_; });
  return revision_;
}

std::vector<LayerOutput> MapperHost::WriteLayers(const LayerContext& ctx) {
  FeedOnce();
  std::lock_guard<std::mutex> feeding(feed_mutex_);
  std::vector<LayerOutput> out;
  for (auto& m : mappers_) out.push_back(m->WriteLayers(ctx));
  return out;
}

core::ModuleCounters MapperHost::Diagnostics() const {
  core::ModuleCounters out;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    out["mapping"] = counts_;
  }
  for (const auto& m : mappers_) out["mappers." + m->name()] = m->Diagnostics();
  return out;
}

}  // namespace fieldslam::mappers
