// The whole dataset: layout, determinism (same seed, same bytes), config round trip.
#include "sim/dataset.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <variant>

#include "core/logger.hpp"
#include "io/dataset.hpp"
#include "sim/world.hpp"
#include "test/support/data.hpp"

namespace fieldslam::sim {
namespace {

namespace fs = std::filesystem;

SimOptions Small(const std::string& world) {
  SimOptions o;
  o.world = world;
  o.duration_s = 2.0;
  o.canal.length_m = 80.0;
  o.lidar.azimuth_step_deg = 1.0;
  o.camera.width = 188;
  o.camera.height = 120;
  o.camera.fx = o.camera.fy = 115.0;
  o.camera.cx = 94.0;
  o.camera.cy = 60.0;
  o.camera.rate_hz = 5.0;
  return o;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::map<std::string, std::string> ReadTree(const std::string& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    files[fs::relative(e.path(), dir).string()] = ReadFile(e.path().string());
  }
  return files;
}

TEST(GenerateDataset, SameSeedGivesTheSameBytesAndTheDocumentedLayout) {
  const std::string a = test::MakeTempDir("sim_a"), b = test::MakeTempDir("sim_b"),
                    c = test::MakeTempDir("sim_c");
  SimOptions o = Small("canal");
  o.camera.write_color = true;
  o.camera.label_noise_fraction = 0.2;
  const DatasetSummary sa = GenerateDataset(o, a);
  GenerateDataset(o, b);
  o.seed = 2;
  GenerateDataset(o, c);
  const auto fa = ReadTree(a), fb = ReadTree(b), fc = ReadTree(c);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    ASSERT_TRUE(fb.count(name)) << name;
    EXPECT_TRUE(fb.at(name) == bytes) << name << " differs between identical runs";
  }
  EXPECT_NE(fa.at("mav0/imu0/data.csv"), fc.at("mav0/imu0/data.csv"));
  for (const char* f : {"config.yaml",
                        "groundtruth.tum",
                        "mav0/imu0/data.csv",
                        "mav0/imu0/sensor.yaml",
                        "mav0/gnss0/data.csv",
                        "mav0/gnss0/sensor.yaml",
                        "mav0/lidar0/data.csv",
                        "mav0/lidar0/sensor.yaml",
                        "mav0/cam0/data.csv",
                        "mav0/cam0/sensor.yaml",
                        "mav0/cam1/data.csv",
                        "mav0/label0/data.csv",
                        "mav0/color0/data.csv",
                        "mav0/color0/sensor.yaml",
                        "mav0/state_groundtruth_estimate0/data.csv",
                        "ground_truth/canal_profile.csv",
                        "ground_truth/obstacles.csv",
                        "ground_truth/water_polygon.geojson",
                        "ground_truth/classes.csv",
                        "ground_truth/world.yaml"}) {
    EXPECT_TRUE(fa.count(f)) << f;
  }
  EXPECT_EQ(sa.imu_samples, 401u);
  EXPECT_EQ(sa.lidar_scans, 20u);
  EXPECT_EQ(sa.camera_frames, 11u);
  EXPECT_EQ(fa.at("mav0/imu0/data.csv").rfind("#timestamp [ns],w_RS_S_x [rad s^-1]", 0), 0u);
  // color0 has cam0's index and geometry.
  EXPECT_EQ(fa.at("mav0/color0/data.csv"), fa.at("mav0/cam0/data.csv"));
  const std::string& cam0_yaml = fa.at("mav0/cam0/sensor.yaml");
  const std::string& color_yaml = fa.at("mav0/color0/sensor.yaml");
  EXPECT_EQ(color_yaml.substr(color_yaml.find('\n')),
            cam0_yaml.substr(cam0_yaml.find('\n')) + "color_image: true\n");
  // The written config reads back to the same options.
  const SimOptions back = LoadSimOptions(a + "/config.yaml");
  EXPECT_EQ(back.canal.length_m, 80.0);
  EXPECT_EQ(back.camera.width, 188);
  EXPECT_EQ(back.trajectory.type, "canal_follow");
}

cv::Mat ReadPng(const std::string& path) {
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  EXPECT_FALSE(m.empty()) << path;
  return m;
}

std::vector<std::string> Frames(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir + "/mav0/cam0/data")) {
    names.push_back(e.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

// color0 beside the truth labels of the same frames (forest: ground, trunks, crowns, fuel), and
// a second run with label noise: the grey images are the same bytes in both.
TEST(GenerateDataset, ColorImagesShowGreenVegetationAndLabelNoiseHitsItsFraction) {
  SimOptions o = Small("forest");
  o.lidar.enabled = false;
  o.gnss.enabled = false;
  o.camera.write_color = true;
  const std::string clean = test::MakeTempDir("sim_color"), noisy = test::MakeTempDir("sim_noisy");
  GenerateDataset(o, clean);
  o.camera.write_color = false;
  o.camera.label_noise_fraction = 0.2;
  GenerateDataset(o, noisy);
  EXPECT_FALSE(fs::exists(noisy + "/mav0/color0"));

  const auto frames = Frames(clean);
  ASSERT_EQ(frames.size(), 11u);
  double exg_sum[kNumClasses] = {}, exg_sum2[kNumClasses] = {};
  std::size_t count[kNumClasses] = {}, pixels = 0, changed = 0;
  std::vector<double> vegetation_exg;
  // Share of pixels whose normalized ExG (2G - R - B) / (R + G + B) exceeds 0.06 (the classical
  // labeler's default cut), per class: shading cancels in it, noise and haze do not.
  std::size_t green[kNumClasses] = {};
  for (const auto& name : frames) {
    for (const char* cam : {"cam0", "cam1"}) {
      const std::string rel = std::string("/mav0/") + cam + "/data/" + name;
      EXPECT_TRUE(ReadFile(clean + rel) == ReadFile(noisy + rel))
          << rel << ": the grey image depends on write_color or label noise";
    }
    const cv::Mat bgr = ReadPng(clean + "/mav0/color0/data/" + name);
    const cv::Mat labels = ReadPng(clean + "/mav0/label0/data/" + name);
    const cv::Mat noisy_labels = ReadPng(noisy + "/mav0/label0/data/" + name);
    ASSERT_EQ(bgr.type(), CV_8UC3);
    ASSERT_EQ(bgr.cols, 188);
    ASSERT_EQ(bgr.rows, 120);
    ASSERT_EQ(labels.type(), CV_8UC1);
    ASSERT_EQ(noisy_labels.type(), CV_8UC1);
    for (int v = 0; v < bgr.rows; ++v) {
      for (int u = 0; u < bgr.cols; ++u) {
        const cv::Vec3b p = bgr.at<cv::Vec3b>(v, u);  // OpenCV order: B, G, R
        const double exg = 2.0 * p[1] - p[2] - p[0];
        const int c = labels.at<std::uint8_t>(v, u);
        ASSERT_LT(c, kNumClasses);
        exg_sum[c] += exg;
        exg_sum2[c] += exg * exg;
        ++count[c];
        if (exg > 0.06 * (p[0] + p[1] + p[2])) ++green[c];
        if (c == kClassCrown || c == kClassFuel) vegetation_exg.push_back(exg);
        ++pixels;
        if (noisy_labels.at<std::uint8_t>(v, u) != c) ++changed;
      }
    }
  }
  const auto mean = [&](int c) { return exg_sum[c] / static_cast<double>(count[c]); };
  for (int c = 0; c < kNumClasses; ++c) {
    if (count[c] == 0) continue;
    const double m = mean(c);
    std::printf("ExG %-8s %7zu px  mean %6.1f  std %5.1f  normalized ExG > 0.06: %.3f\n",
                ClassName(c), count[c], m,
                std::sqrt(std::max(0.0, exg_sum2[c] / static_cast<double>(count[c]) - m * m)),
                static_cast<double>(green[c]) / static_cast<double>(count[c]));
  }
  for (int c : {kClassGround, kClassCrown, kClassFuel}) ASSERT_GT(count[c], 500u) << c;
  EXPECT_GT(mean(kClassCrown), 0.0);
  EXPECT_GT(mean(kClassFuel), 0.0);
  EXPECT_GT(mean(kClassCrown), mean(kClassGround) + 10.0);
  EXPECT_GT(mean(kClassFuel), mean(kClassGround) + 10.0);
  EXPECT_LT(std::abs(mean(kClassGround)), 8.0);  // soil and litter: no green excess
  if (count[kClassTrunk] > 100) {
    EXPECT_LT(mean(kClassTrunk), 8.0);
  }
  // Not trivially separable: some shadowed or hazy vegetation is no greener than bare ground.
  const double ground_sd =
      std::sqrt(exg_sum2[kClassGround] / static_cast<double>(count[kClassGround]) -
                mean(kClassGround) * mean(kClassGround));
  const double threshold = mean(kClassGround) + 2.0 * ground_sd;
  const auto below = std::count_if(vegetation_exg.begin(), vegetation_exg.end(),
                                   [&](double e) { return e < threshold; });
  const double overlap = static_cast<double>(below) / static_cast<double>(vegetation_exg.size());
  std::printf("vegetation below ground mean + 2 sd (%.1f): %.3f\n", threshold, overlap);
  EXPECT_GT(overlap, 0.01);
  EXPECT_LT(overlap, 0.5);

  const double fraction = static_cast<double>(changed) / static_cast<double>(pixels);
  std::printf("label0 pixels changed by label_noise_fraction 0.2: %.4f of %zu\n", fraction, pixels);
  EXPECT_NEAR(fraction, 0.2, 0.01);
}

// Read back through fieldslam's own readers (io/dataset.hpp): every sensor the simulator
// wrote comes out of the one time-ordered stream, with the written counts.
TEST(ReadBack, IoReadsEverySimulatedSensor) {
  const SimOptions o = Small("canal");
  const std::string dir = test::MakeTempDir("sim_read_back");
  const DatasetSummary written = GenerateDataset(o, dir);

  const io::DatasetInfo info = io::InspectDataset(dir);
  EXPECT_EQ(info.format, "euroc");
  EXPECT_TRUE(info.has_imu && info.has_stereo && info.has_lidar && info.has_gnss);
  EXPECT_EQ(info.ground_truth_format, "euroc");

  auto log = std::make_shared<core::MemoryLogger>();
  auto source = io::OpenDataset(dir, {}, log);
  std::map<std::string, std::size_t> counts;
  core::Timestamp last = std::numeric_limits<core::Timestamp>::min();
  std::size_t lidar_points = 0;
  bool has_point_time = true;
  while (auto m = source->Next()) {
    ++counts[core::KindOf(*m)];
    EXPECT_GE(core::StampOf(*m), last);
    last = core::StampOf(*m);
    if (const auto* scan = std::get_if<std::shared_ptr<const core::LidarScan>>(&*m)) {
      lidar_points += (*scan)->points.size();
      has_point_time = has_point_time && (*scan)->has_point_time && (*scan)->has_ring;
    }
  }
  EXPECT_EQ(counts["imu"], written.imu_samples);
  EXPECT_EQ(counts["stereo"], written.camera_frames);
  EXPECT_EQ(counts["lidar"], written.lidar_scans);
  EXPECT_EQ(counts["gnss"], written.gnss_fixes);
  EXPECT_EQ(lidar_points, written.lidar_points);
  EXPECT_TRUE(has_point_time);
  EXPECT_EQ(log->Count(core::LogLevel::kWarning), 0u);
}

}  // namespace
}  // namespace fieldslam::sim
