// mappers/: the host feeds the mappers from a bounded queue and the PoseBus, off the caller's
// thread; a revision that moves every keyframe by one rigid transform re-places the point map
// and the water layer by exactly that transform; bad data (no points, NaN points, a keyframe
// that never gets a pose, a revision of an unknown keyframe) is warned about and the mappers go
// on (a pose of a keyframe without data is counted, not warned: IMU-forced keyframes have
// none); unknown mapper names are config errors naming the known ones.
#include "mappers/mapper_host.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <thread>

#include "core/error.hpp"
#include "mappers/mapper_registry.hpp"
#include "mappers/point_map/point_map_mapper.hpp"
#include "mappers/water/water_mapper.hpp"
#include "test/mappers/synthetic_canal.hpp"

namespace fieldslam::mappers {
namespace {

constexpr int kKeyframes = 40;
constexpr double kStep_m = 1.0;

core::KeyframeData DataOf(std::int64_t id, std::vector<Eigen::Vector3f> points) {
  core::KeyframeData d;
  d.keyframe_id = id;
  d.stamp_ns = id * 250'000'000;
  d.source = "lidar";
  d.gravity_aligned = true;
  d.points_body = std::make_shared<const std::vector<Eigen::Vector3f>>(std::move(points));
  return d;
}

std::vector<core::KeyframePose> Poses(const core::SE3& T, int revision) {
  std::vector<core::KeyframePose> out;
  for (int k = 0; k < kKeyframes; ++k) {
    core::KeyframePose p;
    p.id = k;
    p.stamp_ns = static_cast<core::Timestamp>(k) * 250'000'000;
    p.T_world_body =
        T * core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(kStep_m * k, 0.0, 2.5));
    p.revision = revision;
    out.push_back(p);
  }
  return out;
}

struct Rig {
  core::PoseBus bus;
  std::shared_ptr<core::MemoryLogger> log = std::make_shared<core::MemoryLogger>();
  std::unique_ptr<MapperHost> host;
  point_map::PointMapMapper* point_map = nullptr;
  water::WaterMapper* water = nullptr;

  explicit Rig(int queue_size = 512, const std::string& when_full = "wait") {
    MappingOptions o;
    o.queue_size = queue_size;
    o.when_full = when_full;
    std::vector<std::unique_ptr<Mapper>> m;
    m.push_back(std::make_unique<point_map::PointMapMapper>(point_map::PointMapOptions{}, log));
    point_map = static_cast<point_map::PointMapMapper*>(m.back().get());
    m.push_back(std::make_unique<water::WaterMapper>(water::WaterLayerOptions{}, log));
    water = static_cast<water::WaterMapper*>(m.back().get());
    host = std::make_unique<MapperHost>(o, std::move(m), bus, log);
  }
  void FeedCanal() {
    const test::SyntheticCanal canal;
    for (int k = 0; k < kKeyframes; ++k)
      host->Accept(DataOf(k, test::CanalScanAt(canal, kStep_m * k, static_cast<unsigned>(k))));
  }
  std::size_t Warnings() const {
    std::size_t n = 0;
    for (const auto& r : log->records()) n += r.level == core::LogLevel::kWarning;
    return n;
  }
};

double Gap(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return (a - b).norm(); }

TEST(MapperHost, ARigidRevisionRePlacesThePointMapAndTheWaterLayerExactly) {
  Rig rig;
  rig.bus.Publish(Poses(core::SE3(), 0));
  rig.FeedCanal();
  rig.host->Drain();
  const std::vector<Eigen::Vector3d> map_a = rig.point_map->WorldPoints();
  const water::WaterLayer a = rig.water->Layer();
  ASSERT_GT(map_a.size(), 1000u);
  ASSERT_GT(a.points.size(), 1000u);
  ASSERT_GT(a.path.path.size(), 2u);
  // The layer itself is right on this canal (7.1 m wide, banks 3.1 m high, one floating box).
  int wet = 0;
  for (const auto& p : a.profile) {
    if (!p.section.valid || p.section.dry) continue;
    ++wet;
    EXPECT_NEAR(p.section.width_m, 7.1, 0.1) << "at " << p.chainage_m << " m";
    EXPECT_NEAR(p.section.height_m, 3.1, 0.05) << "at " << p.chainage_m << " m";
  }
  EXPECT_GE(wet, 2);
  ASSERT_EQ(a.obstacles.size(), 1u);
  EXPECT_LT((a.obstacles[0].center - test::SyntheticCanal{}.floating_center).head<2>().norm(), 0.3);

  // A GNSS-like correction: yaw 30 deg and a shift, the world staying gravity-aligned.
  const core::SE3 T(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 6, Eigen::Vector3d::UnitZ())),
                    Eigen::Vector3d(5.0, -3.0, 0.2));
  rig.bus.Publish(Poses(T, 1));
  rig.host->Drain();
  const std::vector<Eigen::Vector3d> map_b = rig.point_map->WorldPoints();
  const water::WaterLayer b = rig.water->Layer();

  ASSERT_EQ(map_b.size(), map_a.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < map_a.size(); ++i)
    worst = std::max(worst, Gap(map_b[i], T * map_a[i]));
  EXPECT_LT(worst, 1e-6);

  ASSERT_EQ(b.points.size(), a.points.size());
  worst = 0.0;
  for (std::size_t i = 0; i < a.points.size(); ++i) {
    worst = std::max(worst, Gap(b.points[i], T * a.points[i]));
    EXPECT_EQ(b.classes[i], a.classes[i]);
  }
  EXPECT_LT(worst, 1e-6);
  ASSERT_EQ(b.path.path.size(), a.path.path.size());
  for (std::size_t i = 0; i < a.path.path.size(); ++i)
    EXPECT_LT(Gap(b.path.path[i], T * a.path.path[i]), 1e-6);
  ASSERT_EQ(b.profile.size(), a.profile.size());
  for (std::size_t i = 0; i < a.profile.size(); ++i) {
    const auto& sa = a.profile[i].section;
    const auto& sb = b.profile[i].section;
    EXPECT_EQ(sb.valid, sa.valid);
    EXPECT_NEAR(sb.width_m, sa.width_m, 1e-6);
    EXPECT_NEAR(sb.height_m, sa.height_m, 1e-6);
    if (!sa.valid || sa.dry) continue;
    const Eigen::Vector3d la(sa.left_edge.x(), sa.left_edge.y(), sa.water_z);
    EXPECT_LT(Gap(Eigen::Vector3d(sb.left_edge.x(), sb.left_edge.y(), sb.water_z), T * la), 1e-6);
  }
  ASSERT_EQ(b.obstacles.size(), a.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i)
    EXPECT_LT(Gap(b.obstacles[i].center, T * a.obstacles[i].center), 1e-6);
}

TEST(MapperHost, BadDataIsWarnedAboutAndTheMappersGoOn) {
  Rig rig;
  rig.FeedCanal();
  rig.host->Accept(DataOf(100, {}));  // an empty scan
  std::vector<Eigen::Vector3f> with_nan = test::CanalScanAt(test::SyntheticCanal{}, 10.0, 7);
  with_nan[3] = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  with_nan[9].x() = std::numeric_limits<float>::infinity();
  rig.host->Accept(DataOf(5, with_nan));  // replaces keyframe 5's data, two bad points
  rig.host->Accept(DataOf(200, test::CanalScanAt(test::SyntheticCanal{}, 3.0, 9)));  // no pose
  auto poses = Poses(core::SE3(), 0);
  core::KeyframePose stranger = poses.back();
  stranger.id = 300;  // never published before, arriving as a revision
  stranger.revision = 2;
  poses.push_back(stranger);
  rig.bus.Publish(poses);
  rig.host->Drain();

  const auto out = std::filesystem::temp_directory_path() /
                   ("fieldslam_mapper_bad_" + std::to_string(::getpid()));
  std::filesystem::create_directories(out);
  LayerContext ctx;
  ctx.out_dir = out.string();
  const std::vector<LayerOutput> layers = rig.host->WriteLayers(ctx);
  ASSERT_EQ(layers.size(), 2u);
  for (const auto& l : layers)
    for (const auto& f : l.files) EXPECT_TRUE(std::filesystem::exists(f)) << f;
  const auto d = rig.host->Diagnostics();
  for (const char* m : {"mappers.point_map", "mappers.water"}) {
    EXPECT_EQ(d.at(m).at("empty_scans"), 1.0) << m;
    EXPECT_EQ(d.at(m).at("non_finite_points"), 2.0) << m;
    EXPECT_EQ(d.at(m).at("poses_without_data"), 1.0) << m;  // keyframe 300
    EXPECT_EQ(d.at(m).at("unplaced_keyframes"), 1.0) << m;  // keyframe 200
  }
  EXPECT_GE(rig.Warnings(), 6u);  // empty scan, NaN points, unplaced keyframe; per mapper
  std::filesystem::remove_all(out);
}

TEST(MapperHost, AFullQueueDropsAndCountsInsteadOfBlocking) {
  Rig rig(/*queue_size=*/3, "drop");
  rig.FeedCanal();  // 40 keyframes, nobody draining
  const auto d = rig.host->Diagnostics().at("mapping");
  EXPECT_EQ(d.at("queued"), 40.0);
  EXPECT_EQ(d.at("dropped"), 37.0);
  EXPECT_EQ(d.at("max_queue_depth"), 3.0);
  EXPECT_EQ(rig.Warnings(), 1u);  // one warning, the rest counted
}

TEST(MapperHost, WithWaitAFullQueueHoldsTheProducerInsteadOfDropping) {
  Rig rig(/*queue_size=*/3, "wait");
  std::thread mapper([&] { rig.host->Serve(); });
  rig.FeedCanal();  // blocks while 3 wait, never drops
  rig.bus.Publish(Poses(core::SE3(), 0));
  rig.bus.Close();
  rig.host->Close();
  mapper.join();
  const auto d = rig.host->Diagnostics().at("mapping");
  EXPECT_EQ(d.Has("dropped"), false);
  EXPECT_EQ(d.at("fed"), 40.0);
  EXPECT_LE(d.at("max_queue_depth"), 3.0);
}

TEST(MapperHost, ServeReturnsOnCloseEvenWhenTheBusNeverCloses) {
  // A run that fails mid-stream closes the host, never the bus: the mapper thread must end.
  Rig rig;
  std::thread mapper([&] { rig.host->Serve(); });
  rig.FeedCanal();
  rig.host->Close();
  mapper.join();
  rig.host->Accept(DataOf(99, test::CanalScanAt(test::SyntheticCanal{}, 0.0, 1)));  // ignored
  EXPECT_EQ(rig.host->Diagnostics().at("mapping").at("queued"), 40.0);
}

TEST(MapperHost, ServesOnItsOwnThreadUntilClosed) {
  Rig rig;
  std::thread mapper([&] { rig.host->Serve(); });
  rig.FeedCanal();
  rig.bus.Publish(Poses(core::SE3(), 0));
  rig.bus.Close();
  rig.host->Close();
  mapper.join();
  EXPECT_EQ(rig.host->Diagnostics().at("mapping").at("fed"), 40.0);
  EXPECT_EQ(rig.point_map->keyframes(), 40u);
  std::size_t placed = 0;
  rig.point_map->WorldPoints(&placed);
  EXPECT_EQ(placed, 40u);
}

TEST(MapperRegistry, AnUnknownMapperIsAConfigErrorNamingTheKnownOnes) {
  const MapperRegistry r = DefaultMapperRegistry();
  EXPECT_NO_THROW(r.Check({"point_map", "water"}, "run.yaml"));
  try {
    r.Check({"point_map", "lakes"}, "run.yaml");
    FAIL() << "no error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kConfig);
    const std::string what = e.what();
    EXPECT_NE(what.find("run.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("mapping.mappers"), std::string::npos) << what;
    EXPECT_NE(
        what.find(
            "unknown mapper 'lakes' (known: point_map, semantic, terrain, vegetation, water)"),
        std::string::npos)
        << what;
  }
}

}  // namespace
}  // namespace fieldslam::mappers
