// core/: the PoseBus across threads (snapshots stay consistent and immutable while the
// publisher goes on, mailboxes get the newest revision of every keyframe) and the snapshot's
// storage (sparse ids, a long run, negative ids rejected).
#include "core/pose_bus.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <map>
#include <numeric>
#include <string>
#include <thread>
#include <vector>

#include "core/error.hpp"

namespace fieldslam::core {
namespace {

using std::chrono::milliseconds;
using Clock = std::chrono::steady_clock;

constexpr std::int64_t kWindow = 10;

// A pose whose payload repeats its revision, so a torn or mixed-up copy shows.
KeyframePose Pose(std::int64_t id, int revision, bool final = false) {
  KeyframePose p;
  p.id = id;
  p.stamp_ns = id ^ 0x5a5a;  // any function of id, defined for every id
  p.T_world_body.translation = Eigen::Vector3d(static_cast<double>(id), revision, 0.0);
  p.covariance(0, 0) = revision;
  p.revision = revision;
  p.final = final;
  return p;
}

bool PayloadMatches(const KeyframePose& p) {
  return p.stamp_ns == (p.id ^ 0x5a5a) &&
         p.T_world_body.translation.x() == static_cast<double>(p.id) &&
         p.T_world_body.translation.y() == p.revision && p.covariance(0, 0) == p.revision;
}

// Publication s (1-based) adds keyframe s - 1 and revises the window before it; every
// kLoopEvery-th one revises every keyframe (a loop closure). Each pose's revision is s.
constexpr std::uint64_t kLoopEvery = 500;

std::vector<KeyframePose> Publication(std::uint64_t s) {
  const auto k = static_cast<std::int64_t>(s) - 1;
  const std::int64_t first = s % kLoopEvery == 0 ? 0 : std::max<std::int64_t>(0, k - kWindow + 1);
  std::vector<KeyframePose> batch;
  for (std::int64_t id = first; id <= k; ++id) batch.push_back(Pose(id, static_cast<int>(s)));
  return batch;
}

// The revision keyframe `id` has after publications 1..q (it exists for id < q).
int ExpectedRevision(std::uint64_t q, std::int64_t id) {
  const std::uint64_t window = std::min<std::uint64_t>(q, static_cast<std::uint64_t>(id) + kWindow);
  const std::uint64_t loop = q / kLoopEvery * kLoopEvery;
  return static_cast<int>(loop > static_cast<std::uint64_t>(id) ? std::max(window, loop) : window);
}

// Empty when `snapshot` is what publications 1..sequence() make, else what is wrong.
std::string Inconsistency(const PoseSnapshot& snapshot) {
  const std::uint64_t q = snapshot.sequence();
  if (snapshot.size() != q) return "size " + std::to_string(snapshot.size());
  std::int64_t next = 0;
  for (const KeyframePose& p : snapshot) {
    if (p.id != next) return "iteration skipped to id " + std::to_string(p.id);
    if (p.revision != ExpectedRevision(q, p.id) || !PayloadMatches(p))
      return "keyframe " + std::to_string(p.id) + " at revision " + std::to_string(p.revision);
    if (snapshot.Find(p.id) != &p)
      return "Find disagrees with iteration at " + std::to_string(p.id);
    ++next;
  }
  if (next != static_cast<std::int64_t>(q)) return "iterated " + std::to_string(next);
  if (snapshot.Find(next) != nullptr) return "a keyframe past the end";
  return "";
}

TEST(PoseBus, SnapshotsStayConsistentWhileThePublisherGoesOn) {
  constexpr std::uint64_t kPublications = 3000;
  constexpr int kReaders = 3;
  PoseBus bus;
  std::atomic<bool> done{false};
  std::atomic<int> started{0};
  std::thread publisher([&] {
    while (started < kReaders) std::this_thread::yield();
    for (std::uint64_t s = 1; s <= kPublications; ++s) {
      bus.Publish(Publication(s));
      // A breath now and then, so that the readers see many sequences, not just the last.
      if (s % 100 == 0) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    done = true;
  });
  std::vector<std::string> failures(kReaders);
  std::vector<int> midway(kReaders, 0);  // looks at a snapshot while the publisher went on
  std::vector<std::thread> readers;
  for (int r = 0; r < kReaders; ++r) {
    readers.emplace_back([&, r] {
      std::shared_ptr<const PoseSnapshot> held;  // kept from an early look to the end
      std::vector<KeyframePose> held_copy;
      std::uint64_t last = 0;
      int looks = 0;
      while (failures[r].empty()) {
        const bool finished = done;
        const auto snapshot = bus.Latest();
        if (looks++ == 0) ++started;
        if (snapshot->sequence() < last) failures[r] = "sequence went back";
        last = snapshot->sequence();
        if (last > 0 && last < kPublications) ++midway[r];
        const std::string wrong = Inconsistency(*snapshot);
        if (!wrong.empty()) failures[r] = "snapshot " + std::to_string(last) + ": " + wrong;
        if (!held && last > 0) {
          held = snapshot;
          held_copy.assign(held->begin(), held->end());
        }
        if (finished) break;
      }
      if (held && failures[r].empty()) {
        std::vector<KeyframePose> now(held->begin(), held->end());
        const bool same = std::equal(now.begin(), now.end(), held_copy.begin(), held_copy.end(),
                                     [](const KeyframePose& a, const KeyframePose& b) {
                                       return a.id == b.id && a.revision == b.revision &&
                                              a.final == b.final && PayloadMatches(a);
                                     });
        if (!same || !Inconsistency(*held).empty()) failures[r] = "a held snapshot changed";
      }
    });
  }
  publisher.join();
  for (auto& t : readers) t.join();
  for (int r = 0; r < kReaders; ++r) EXPECT_EQ(failures[r], "") << "reader " << r;
  EXPECT_GT(std::accumulate(midway.begin(), midway.end(), 0), 0);
  const auto last = bus.Latest();
  EXPECT_EQ(last->sequence(), kPublications);
  EXPECT_EQ(Inconsistency(*last), "");
}

TEST(PoseBus, WaitWakesOnAPublicationAndOnClose) {
  PoseBus bus;
  auto subscription = bus.Subscribe();
  auto t0 = Clock::now();
  EXPECT_TRUE(subscription->Wait(milliseconds(20)).empty());  // nothing came: timeout
  EXPECT_GE(Clock::now() - t0, milliseconds(15));
  EXPECT_FALSE(subscription->Done());

  std::thread publisher([&] {
    std::this_thread::sleep_for(milliseconds(30));
    bus.Publish({Pose(0, 0)});
  });
  t0 = Clock::now();
  const std::vector<KeyframePose> got = subscription->Wait(milliseconds(10'000));
  EXPECT_LT(Clock::now() - t0, milliseconds(5'000));  // woken, not timed out
  ASSERT_EQ(got.size(), 1u);
  EXPECT_EQ(got[0].id, 0);
  publisher.join();

  std::thread closer([&] {
    std::this_thread::sleep_for(milliseconds(30));
    bus.Close();
  });
  t0 = Clock::now();
  EXPECT_TRUE(subscription->Wait(milliseconds(10'000)).empty());
  EXPECT_LT(Clock::now() - t0, milliseconds(5'000));
  EXPECT_TRUE(subscription->Done());
  closer.join();
}

TEST(PoseBus, EverySubscriberGetsTheNewestRevisionOfEveryKeyframe) {
  constexpr std::int64_t kKeyframes = 2000;
  constexpr int kSubscribers = 8;
  PoseBus bus;
  std::vector<std::shared_ptr<PoseSubscription>> subscriptions;
  for (int i = 0; i < kSubscribers; ++i) subscriptions.push_back(bus.Subscribe());
  std::vector<std::map<std::int64_t, KeyframePose>> seen(kSubscribers);
  std::vector<std::string> failures(kSubscribers);
  std::vector<std::thread> readers;
  for (int i = 0; i < kSubscribers; ++i) {
    readers.emplace_back([&, i] {
      int rounds = 0;
      while (!subscriptions[i]->Done()) {
        // Half poll, half wait; the odd ones dawdle so their mailboxes fill up meanwhile.
        const std::vector<KeyframePose> got =
            i % 2 ? subscriptions[i]->Poll() : subscriptions[i]->Wait(milliseconds(50));
        for (std::size_t j = 0; j < got.size(); ++j) {
          if (j > 0 && got[j].id <= got[j - 1].id) failures[i] = "not one entry per id, by id";
          auto [it, fresh] = seen[i].emplace(got[j].id, got[j]);
          if (!fresh && it->second.revision > got[j].revision) failures[i] = "revision went back";
          it->second = got[j];
        }
        if (i % 2 && ++rounds % 8 == 0) std::this_thread::sleep_for(milliseconds(1));
      }
    });
  }
  for (std::int64_t k = 0; k < kKeyframes; ++k) {
    std::vector<KeyframePose> batch;
    for (std::int64_t id = std::max<std::int64_t>(0, k - kWindow + 1); id <= k; ++id)
      batch.push_back(Pose(id, static_cast<int>(k - id)));
    bus.Publish(batch);
    if (k >= kWindow - 1) bus.Publish({Pose(k - kWindow + 1, kWindow - 1, true)});
  }
  std::vector<KeyframePose> tail;  // the window's last keyframes leave it at the end
  for (std::int64_t id = kKeyframes - kWindow + 1; id < kKeyframes; ++id)
    tail.push_back(Pose(id, static_cast<int>(kKeyframes - 1 - id), true));
  bus.Publish(tail);
  bus.Close();
  for (auto& t : readers) t.join();
  for (int i = 0; i < kSubscribers; ++i) {
    EXPECT_EQ(failures[i], "") << "subscriber " << i;
    ASSERT_EQ(seen[i].size(), static_cast<std::size_t>(kKeyframes)) << "subscriber " << i;
    for (const auto& [id, p] : seen[i]) {
      const int newest = static_cast<int>(std::min<std::int64_t>(kWindow - 1, kKeyframes - 1 - id));
      ASSERT_EQ(p.revision, newest) << "subscriber " << i << ", keyframe " << id;
      ASSERT_TRUE(p.final) << "subscriber " << i << ", keyframe " << id;
      ASSERT_TRUE(PayloadMatches(p));
    }
  }
}

TEST(PoseBus, ASubscriptionAfterCloseIsDone) {
  PoseBus bus;
  bus.Publish({Pose(0, 0)});
  bus.Close();
  auto late = bus.Subscribe();
  EXPECT_TRUE(late->Done());
  EXPECT_TRUE(late->Poll().empty());
  const auto t0 = Clock::now();
  EXPECT_TRUE(late->Wait(milliseconds(10'000)).empty());
  EXPECT_LT(Clock::now() - t0, milliseconds(5'000));
  EXPECT_NE(bus.Latest()->Find(0), nullptr);  // the snapshot is still there to read
}

TEST(PoseBus, AReleasedSubscriberIsForgotten) {
  PoseBus bus;
  auto kept = bus.Subscribe();
  auto dropped = bus.Subscribe();
  auto other = bus.Subscribe();
  EXPECT_EQ(bus.SubscriberCount(), 3u);
  const std::weak_ptr<PoseSubscription> weak = dropped;
  dropped.reset();
  EXPECT_TRUE(weak.expired());  // the bus held no strong reference
  bus.Publish({Pose(0, 0)});
  EXPECT_EQ(bus.SubscriberCount(), 2u);
  EXPECT_EQ(kept->Poll().size(), 1u);
  EXPECT_EQ(other->Poll().size(), 1u);
  bus.Close();
  EXPECT_TRUE(kept->Done());
}

TEST(PoseBus, NegativeIdsAreRejected) {
  PoseBus bus;
  auto subscription = bus.Subscribe();
  try {
    bus.Publish({Pose(3, 0), Pose(-1, 0)});
    ADD_FAILURE() << "no error for id -1";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInvalidArgument);
    EXPECT_NE(e.message().find("-1"), std::string::npos) << e.message();
  }
  // Nothing of the batch went out.
  EXPECT_EQ(bus.Latest()->sequence(), 0u);
  EXPECT_EQ(bus.Latest()->Find(3), nullptr);
  EXPECT_TRUE(subscription->Poll().empty());
  EXPECT_EQ(bus.Latest()->Find(-1), nullptr);
  bus.Publish({Pose(3, 0)});
  EXPECT_NE(bus.Latest()->Find(3), nullptr);
}

TEST(PoseSnapshot, SparseIdsInAnyOrder) {
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();
  const std::vector<std::int64_t> ids = {1000, 0, kMax, 8, std::int64_t{1} << 40, 7, 123456789};
  PoseBus bus;
  EXPECT_TRUE(bus.Latest()->empty());
  EXPECT_TRUE(bus.Latest()->begin() == bus.Latest()->end());
  std::vector<KeyframePose> batch;
  for (std::int64_t id : ids) batch.push_back(Pose(id, 1));
  bus.Publish(batch);
  const auto snapshot = bus.Latest();
  EXPECT_EQ(snapshot->size(), ids.size());
  for (std::int64_t id : ids) {
    const KeyframePose* p = snapshot->Find(id);
    ASSERT_NE(p, nullptr) << id;
    EXPECT_EQ(p->id, id);
  }
  for (std::int64_t id : {std::int64_t{1}, std::int64_t{9}, std::int64_t{999}, kMax - 1})
    EXPECT_EQ(snapshot->Find(id), nullptr) << id;
  std::vector<std::int64_t> sorted = ids;
  std::sort(sorted.begin(), sorted.end());
  std::vector<std::int64_t> iterated;
  for (const KeyframePose& p : *snapshot) iterated.push_back(p.id);
  EXPECT_EQ(iterated, sorted);

  // A later publication leaves the held snapshot alone; an older revision replaces nothing,
  // the later of two equal revisions in one batch wins.
  KeyframePose later = Pose(8, 1);
  later.final = true;
  bus.Publish({Pose(0, 2), Pose(1000, 0), Pose(8, 1), later});
  EXPECT_EQ(snapshot->Find(0)->revision, 1);
  EXPECT_EQ(snapshot->Find(8)->final, false);
  const auto next = bus.Latest();
  EXPECT_EQ(next->sequence(), 2u);
  EXPECT_EQ(next->Find(0)->revision, 2);
  EXPECT_EQ(next->Find(1000)->revision, 1);
  EXPECT_TRUE(next->Find(8)->final);
  EXPECT_EQ(next->size(), ids.size());
}

TEST(PoseSnapshot, AnHourOfKeyframes) {
  constexpr std::int64_t kKeyframes = 36'000;  // an hour at 10 keyframes per second
  PoseBus bus;
  for (std::int64_t k = 0; k < kKeyframes; ++k) {
    std::vector<KeyframePose> batch;
    for (std::int64_t id = std::max<std::int64_t>(0, k - kWindow + 1); id <= k; ++id)
      batch.push_back(Pose(id, static_cast<int>(k - id)));
    bus.Publish(batch);
  }
  const auto snapshot = bus.Latest();
  ASSERT_EQ(snapshot->size(), static_cast<std::size_t>(kKeyframes));
  for (std::int64_t id = 0; id < kKeyframes; ++id) {
    const KeyframePose* p = snapshot->Find(id);
    ASSERT_NE(p, nullptr) << id;
    ASSERT_EQ(p->revision, std::min<std::int64_t>(kWindow - 1, kKeyframes - 1 - id)) << id;
    ASSERT_TRUE(PayloadMatches(*p)) << id;
  }
  EXPECT_EQ(snapshot->Find(kKeyframes), nullptr);
  EXPECT_EQ(static_cast<std::size_t>(std::distance(snapshot->begin(), snapshot->end())),
            snapshot->size());
}

}  // namespace
}  // namespace fieldslam::core
