// api::System (api/system.hpp) on a simulated canal flight through configs/lidar_inertial.yaml:
// the same trajectory as the estimator run directly, Latest() at IMU rate from another thread,
// stamps checked per stream, nothing accepted after Finish.
#include "api/system.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <thread>

#include "core/error.hpp"
#include "io/file_bytes.hpp"
#include "io/map_file.hpp"
#include "sim/sim_options.hpp"
#include "test/backends/run_support.hpp"

namespace fieldslam {
namespace {

const std::string& Flight() {
  static const std::string dir =
      test::GenerateFlight("sim_canal_small.yaml", "api_canal_flight", [](sim::SimOptions& o) {
        o.duration_s = 20.0;
        o.camera.enabled = false;
      });
  return dir;
}

// A short forest flight with label images, for the semantic mapper fed through Push.
const std::string& ForestFlight() {
  static const std::string dir =
      test::GenerateFlight("sim_forest.yaml", "api_forest_labels", [](sim::SimOptions& o) {
        o.duration_s = 4.0;
        o.trajectory.still_start_s = 1.0;
      });
  return dir;
}

TEST(FlightCache, GeneratesTheFlightsOfThisFile) {
  EXPECT_TRUE(std::filesystem::exists(Flight() + "/groundtruth.tum"));
  EXPECT_TRUE(std::filesystem::exists(ForestFlight() + "/mav0/label0/data.csv"));
}

api::SystemOptions Options() {
  api::SystemOptions o;
  o.config = test::Configs() + "lidar_inertial.yaml";
  o.calibration = api::Recording(Flight(), o.config).calibration();
  return o;
}

std::vector<core::Measurement> Stream() {
  api::Recording recording(Flight(), test::Configs() + "lidar_inertial.yaml");
  std::vector<core::Measurement> out;
  while (auto m = recording.Next()) out.push_back(*m);
  return out;
}

std::string RejectionOf(api::System& system, const core::Measurement& m) {
  try {
    system.Push(m);
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kInvalidArgument);
    return e.what();
  }
  return "";
}

TEST(System, GivesTheEstimatorsTrajectoryAndItsStateAtImuRate) {
  const auto stream = Stream();
  api::System system(Options());
  auto mailbox = system.Subscribe();
  // A controller thread reads Latest() while the sensor thread pushes.
  std::atomic<bool> done{false};
  std::atomic<int> reads{0}, tracking{0};
  std::thread controller([&] {
    while (!done) {
      const api::LatestState s = system.Latest();
      reads += 1;
      if (s.status == api::TrackingStatus::kTracking) tracking += 1;
    }
  });
  std::size_t imu = 0, at_imu_rate = 0;
  for (const auto& m : stream) {
    system.Push(m);
    if (const auto* sample = std::get_if<core::ImuSample>(&m)) {
      const api::LatestState s = system.Latest();
      if (s.status == api::TrackingStatus::kInitializing) continue;
      imu += 1;
      at_imu_rate += s.state.stamp_ns == sample->stamp_ns ? 1 : 0;
      ASSERT_TRUE(s.state.T_world_body.translation.allFinite());
    }
  }
  done = true;
  controller.join();
  system.Finish();
  const auto run = test::RunConfig(test::Configs() + "lidar_inertial.yaml", Flight());
  const core::Trajectory trajectory = system.Trajectory();
  ASSERT_EQ(trajectory.size(), run.trajectory.size());
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    EXPECT_EQ(trajectory[i].stamp_ns, run.trajectory[i].stamp_ns) << i;
    EXPECT_EQ(trajectory[i].T_world_body.translation, run.trajectory[i].T_world_body.translation)
        << i;
  }
  const double ape = test::ScoreAgainstGroundTruth(Flight(), trajectory, {10}).ape.stats.rmse;
  std::printf(
      "api::System on the canal: %zu IMU samples after initialization, %zu with the state "
      "at their stamp; %d Latest() calls from another thread (%d tracking); APE %.3f m\n",
      imu, at_imu_rate, reads.load(), tracking.load(), ape);
  EXPECT_GT(imu, 3000u);
  EXPECT_EQ(at_imu_rate, imu);
  EXPECT_GT(tracking.load(), 0);
  EXPECT_EQ(system.accepted(), stream.size());
  // A sanity bound only: the accuracy is the estimator's (the backends' tests bound it), and the
  // trajectory is the direct run's, compared above.
  EXPECT_LE(ape, 0.5);
  EXPECT_FALSE(mailbox->Poll().empty());
}

TEST(System, RejectsOutOfOrderAndDuplicateStampsWithAReason) {
  const auto stream = Stream();
  api::System system(Options());
  std::size_t k = 0;
  for (; k < stream.size() && k < 500; ++k) system.Push(stream[k]);
  core::ImuSample last;
  for (std::size_t i = k; i-- > 0;)
    if (const auto* s = std::get_if<core::ImuSample>(&stream[i])) {
      last = *s;
      break;
    }
  EXPECT_NE(RejectionOf(system, last).find("the same stamp as the previous imu"),
            std::string::npos);
  core::ImuSample older = last;
  older.stamp_ns -= 1'000'000;
  EXPECT_NE(RejectionOf(system, older).find("older than the previous imu"), std::string::npos);
  EXPECT_EQ(system.accepted(), k);                        // the rejected ones left no trace
  for (; k < stream.size(); ++k) system.Push(stream[k]);  // the stream goes on
  system.Finish();
  system.Finish();  // a second Finish does nothing
  // The map: every keyframe, read back and written again byte for byte.
  const std::string path =
      (std::filesystem::temp_directory_path() / "fieldslam_api_system_test.fsmap").string();
  system.SaveMap(path);
  const io::SavedMap map = io::ReadMap(path);
  EXPECT_GT(map.keyframes.size(), 20u);
  for (std::size_t i = 1; i < map.keyframes.size(); ++i)
    EXPECT_GT(map.keyframes[i].stamp_ns, map.keyframes[i - 1].stamp_ns);
  EXPECT_EQ(io::EncodeMap(map), io::ReadFileBytes(path));
  std::filesystem::remove(path);
  core::ImuSample late = last;
  late.stamp_ns += 1'000'000'000'000LL;
  EXPECT_NE(RejectionOf(system, late).find("finished"), std::string::npos);
}

// The layers of mapping.mappers, fed on the pushing thread or by ServeMappers on another:
// live snapshots while the data comes (growing, at increasing revisions), then the same final
// files byte for byte either way, carried by the saved map.
TEST(System, WritesTheMappersLayersLiveAndFinalFedEitherWay) {
  const auto stream = Stream();
  std::map<std::string, std::string> bytes[2];
  for (int served = 0; served < 2; ++served) {
    api::SystemOptions o = Options();
    o.overrides = {"mapping.mappers=[point_map]"};
    api::System system(o);
    const std::string dir = ::testing::TempDir() + "/api_layers_" + std::to_string(::getpid()) +
                            "_" + std::to_string(served);
    std::filesystem::create_directories(dir + "/live");
    EXPECT_EQ(system.WaitForLayers(0, 0.0), 0u);  // nothing yet
    EXPECT_TRUE(system.MapLayers().empty());
    std::thread mapper;
    if (served == 1) mapper = std::thread([&system] { system.ServeMappers(); });
    // A subscriber: a snapshot at each new revision, on a thread of its own.
    std::vector<std::pair<std::uint64_t, double>> snapshots;  // revision, points
    std::atomic<bool> done{false};
    std::thread watcher([&] {
      std::uint64_t seen = 0;
      while (!done) {
        const std::uint64_t revision = system.WaitForLayers(seen, 0.05);
        if (revision == seen) continue;
        seen = revision;
        const auto live = system.WriteLayers(dir + "/live");
        snapshots.emplace_back(revision, live.at(0).figures.at("points"));
      }
    });
    for (const auto& m : stream) system.Push(m);
    system.Finish();
    done = true;
    watcher.join();
    if (mapper.joinable()) mapper.join();
    // Points can merge when revisions re-place them: only the revisions are monotonic.
    ASSERT_GE(snapshots.size(), 2u);
    EXPECT_GT(snapshots.front().second, 0.0);
    for (std::size_t k = 1; k < snapshots.size(); ++k)
      EXPECT_GT(snapshots[k].first, snapshots[k - 1].first);
    const std::vector<api::LayerFiles> layers = system.WriteLayers(dir);
    ASSERT_EQ(layers.size(), 1u);
    EXPECT_EQ(layers[0].mapper, "point_map");
    ASSERT_FALSE(layers[0].files.empty());
    EXPECT_GT(layers[0].figures.at("points"), snapshots.front().second);
    for (const std::string& f : layers[0].files)
      bytes[served][f.substr(dir.size())] = io::ReadFileBytes(f);
    EXPECT_FALSE(layers[0].figures.empty());
    // The saved map carries the final layers byte for byte.
    system.SaveMap(dir + "/map.fsmap");
    const io::SavedMap map = io::ReadMap(dir + "/map.fsmap");
    ASSERT_EQ(map.layers.size(), layers[0].files.size());
    for (const io::MapLayerFile& f : map.layers) {
      EXPECT_EQ(f.mapper, "point_map");
      EXPECT_EQ(f.bytes, bytes[served].at("/" + f.name)) << f.name;
    }
    EXPECT_EQ(system.MapLayers().size(), map.layers.size());
    std::filesystem::remove_all(dir);
  }
  EXPECT_EQ(bytes[0], bytes[1]);
  EXPECT_GT(bytes[0].begin()->second.size(), 10000u);
}

// Label images pushed like any measurement reach the semantic mapper, not the estimator.
TEST(System, LabelImagesPushedReachTheSemanticMapper) {
  const std::string config = test::Configs() + "forest_semantic.yaml";
  api::Recording recording(ForestFlight(), config);
  api::SystemOptions o;
  o.config = config;
  o.calibration = recording.calibration();
  api::System system(o);
  std::size_t labels = 0;
  while (auto m = recording.Next()) {
    labels += std::holds_alternative<std::shared_ptr<const core::LabelImage>>(*m) ? 1 : 0;
    system.Push(*m);
  }
  system.Finish();
  EXPECT_GE(labels, 30u);
  const std::string dir = ::testing::TempDir() + "/api_semantic_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::vector<api::LayerFiles> layers = system.WriteLayers(dir);
  ASSERT_EQ(layers.size(), 2u);
  EXPECT_EQ(layers[1].mapper, "semantic");
  EXPECT_GT(layers[1].figures.at("keyframes"), 10.0);
  EXPECT_GT(layers[1].figures.at("voxels"), 10000.0);
  EXPECT_GT(layers[1].figures.at("fuel_voxels"), 0.0);
  EXPECT_TRUE(std::filesystem::exists(dir + "/semantic_voxels.ply"));
  std::filesystem::remove_all(dir);
}

TEST(System, ABadConfigIsAConfigError) {
  api::SystemOptions o = Options();
  o.overrides = {"estimator.frontends=[nosuchfrontend]"};
  try {
    api::System system(o);
    FAIL() << "accepted an unknown frontend";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kConfig);
  }
}

}  // namespace
}  // namespace fieldslam
