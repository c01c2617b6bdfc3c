// Agreement with evo on evo's own test data: every run of evo_reference_results.json (168 runs
// of evo v1.36.5) is parsed with the CLI's option parser, evaluated, and every statistic
// compared to 1e-6 relative, n_values exactly, the alignment to 1e-6; the error arrays of all of
// evo's stored result zips (res_files/*.zip: APE, RPE and the old evo_rpe-for-each) are
// compared value by value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "apps/eval_cli/evo_cli.hpp"
#include "eval/evaluate.hpp"
#include "eval/rpe_for_each.hpp"
#include "io/rosbag_io.hpp"
#include "test/support/data.hpp"

namespace fieldslam::eval {
namespace {

const char* kDir = "evo_test";

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

double RelativeError(double got, double want) {
  const double scale = std::max(std::abs(want), 1e-12);
  return std::abs(got - want) / scale;
}

/// Values within 1e-12 of each other both sit at rounding noise (e.g. the APE of the pose that
/// origin alignment maps exactly onto the reference: evo 6.3e-16, ours 1.1e-16); the relative
/// criterion is meaningless there, so such pairs count as equal (and are reported).
constexpr double kNoiseFloor = 1e-12;

std::vector<std::string> SplitWords(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

/// Parses an evo command line ("evo_ape tum REF EST -a ...") with the CLI's own option set.
std::pair<EvoCliOptions, Metric> ParseEvoCommand(const std::string& command) {
  std::vector<std::string> words = SplitWords(command);
  const Metric metric = words.at(0) == "evo_rpe" ? Metric::kRpe : Metric::kApe;
  std::vector<std::string> args(words.begin() + 1, words.end());
  args.at(1) = test::SharedDataPath(std::string(kDir) + "/" + args.at(1));
  args.at(2) = test::SharedDataPath(std::string(kDir) + "/" + args.at(2));
  std::reverse(args.begin(), args.end());  // CLI11 takes the vector in reverse order
  EvoCliOptions options;
  CLI::App app("evo");
  AddEvoOptions(app, options, metric);
  app.parse(args);
  return {options, metric};
}

/// Inputs are shared between runs; reading each file once keeps the suite fast.
class InputCache {
 public:
  const std::pair<io::TrajectoryTable, io::TrajectoryTable>& Get(const EvoCliOptions& o) {
    const std::string key = o.format + "|" + o.ref_path + "|" + o.est_path;
    auto it = cache_.find(key);
    if (it == cache_.end()) it = cache_.emplace(key, LoadEvoInputs(o)).first;
    return it->second;
  }

 private:
  std::map<std::string, std::pair<io::TrajectoryTable, io::TrajectoryTable>> cache_;
};

EvalResult RunEvoCommand(const std::string& command, InputCache& cache) {
  const auto [options, metric] = ParseEvoCommand(command);
  const auto& inputs = cache.Get(options);
  return Evaluate(inputs.first, inputs.second, ToEvalOptions(options, metric));
}

TEST(EvoReference, EveryRunMatchesEvo) {
  FIELDSLAM_REQUIRE_SHARED_DATA("evo_test/evo_reference_results.json");
  const auto runs =
      nlohmann::json::parse(ReadFile(test::SharedDataPath("evo_test/evo_reference_results.json")));
  ASSERT_TRUE(runs.is_array());
  InputCache cache;
  std::size_t matched = 0;
  double worst = 0.0;
  std::string worst_id;
  double worst_alignment = 0.0;
  for (const auto& run : runs) {
    const std::string id = run.at("id");
    SCOPED_TRACE(id + ": " + run.at("evo_command").get<std::string>());
    EvalResult r;
    try {
      r = RunEvoCommand(run.at("evo_command"), cache);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "threw: " << e.what();
      continue;
    }
    bool ok = r.stats.count == run.at("n_values").get<std::size_t>();
    EXPECT_EQ(r.stats.count, run.at("n_values").get<std::size_t>());
    const auto& want = run.at("stats");
    const std::map<std::string, double> got = {{"rmse", r.stats.rmse},     {"mean", r.stats.mean},
                                               {"median", r.stats.median}, {"std", r.stats.std},
                                               {"min", r.stats.min},       {"max", r.stats.max},
                                               {"sse", r.stats.sse}};
    for (const auto& [key, value] : got) {
      const double evo = want.at(key).get<double>();
      if (std::abs(value - evo) <= kNoiseFloor) {
        if (std::abs(value - evo) > 0.0 && RelativeError(value, evo) > 1e-6) {
          std::printf("[evo] %s %s: both at rounding noise (ours %.3g, evo %.3g)\n", id.c_str(),
                      key.c_str(), value, evo);
        }
        continue;
      }
      const double rel = RelativeError(value, evo);
      if (rel > worst) {
        worst = rel;
        worst_id = id + " " + key;
      }
      EXPECT_LE(rel, 1e-6) << key << ": got " << value << ", evo " << want.at(key);
      ok = ok && rel <= 1e-6;
    }
    const auto& t = run.at("alignment_transformation_sim3");
    if (t.is_null()) {
      EXPECT_EQ(r.alignment.mode, AlignmentMode::kNone);
    } else {
      const Eigen::Matrix4d m = r.alignment.Sim3Matrix();
      for (int i = 0; i < 4; ++i) {
        for (int j = 0; j < 4; ++j) {
          const double d = std::abs(m(i, j) - t.at(i).at(j).get<double>());
          worst_alignment = std::max(worst_alignment, d);
          EXPECT_LE(d, 1e-6) << "alignment(" << i << "," << j << ")";
          ok = ok && d <= 1e-6;
        }
      }
    }
    matched += ok ? 1 : 0;
  }
  std::printf(
      "[evo] %zu of %zu runs match evo; worst relative stat error %.3g (%s); worst "
      "alignment element difference %.3g\n",
      matched, runs.size(), worst, worst_id.c_str(), worst_alignment);
  EXPECT_EQ(matched, runs.size());
  EXPECT_EQ(runs.size(), 168u);
}

// --- evo result zips: stored (uncompressed) zip entries holding .npy arrays -------------

std::uint32_t Le(const std::string& s, std::size_t at, int bytes) {
  std::uint32_t v = 0;
  for (int b = bytes - 1; b >= 0; --b) {
    v = (v << 8) | static_cast<unsigned char>(s.at(at + static_cast<std::size_t>(b)));
  }
  return v;
}

/// Entries of a zip whose members are stored without compression (evo's res files are).
std::map<std::string, std::string> ReadStoredZip(const std::string& path) {
  const std::string z = ReadFile(path);
  std::map<std::string, std::string> out;
  std::size_t at = 0;
  while (at + 30 <= z.size() && Le(z, at, 4) == 0x04034b50u) {
    const std::uint32_t method = Le(z, at + 8, 2);
    const std::uint32_t size = Le(z, at + 18, 4);
    const std::uint32_t name_len = Le(z, at + 26, 2);
    const std::uint32_t extra_len = Le(z, at + 28, 2);
    const std::string name = z.substr(at + 30, name_len);
    const std::size_t data = at + 30 + name_len + extra_len;
    EXPECT_EQ(method, 0u) << name << " is compressed; only stored entries are supported";
    out[name] = z.substr(data, size);
    at = data + size;
  }
  return out;
}

/// A 1-D little-endian float64 .npy array.
std::vector<double> ParseNpy(const std::string& npy) {
  EXPECT_EQ(npy.substr(0, 6), std::string("\x93NUMPY"));
  const int major = static_cast<unsigned char>(npy[6]);
  const std::size_t header_len = major == 1 ? Le(npy, 8, 2) : Le(npy, 8, 4);
  const std::size_t data = (major == 1 ? 10 : 12) + header_len;
  const std::string header = npy.substr(major == 1 ? 10 : 12, header_len);
  EXPECT_NE(header.find("'<f8'"), std::string::npos) << header;
  EXPECT_NE(header.find("'fortran_order': False"), std::string::npos) << header;
  const std::size_t n = (npy.size() - data) / 8;
  std::vector<double> v(n);
  std::memcpy(v.data(), npy.data() + data, n * 8);
  return v;
}

void ExpectArraysMatch(const std::vector<double>& got, const std::vector<double>& want,
                       const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  double worst = 0.0;
  for (std::size_t i = 0; i < got.size(); ++i) {
    worst = std::max(worst, RelativeError(got[i], want[i]));
  }
  std::printf("[evo] %s: %zu values, worst relative error %.3g\n", what.c_str(), got.size(), worst);
  EXPECT_LE(worst, 1e-6) << what;
}

/// Every zip of res_files/ is checked; the kind is the part of the name after the estimate
/// ("orb_ape.zip", "sptam_rpe-for-each.zip"). An unknown kind fails the test, so no zip is
/// skipped silently.
TEST(EvoReference, EveryResultZipMatchesEvo) {
  FIELDSLAM_REQUIRE_SHARED_DATA("evo_test/res_files/orb_ape.zip");
  InputCache cache;
  const std::map<std::string, std::string> kitti_est = {{"orb", "KITTI_00_ORB.txt"},
                                                        {"sptam", "KITTI_00_SPTAM.txt"}};
  const std::string dir = test::SharedDataPath("evo_test/res_files");
  std::vector<std::string> zips;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() == ".zip") zips.push_back(entry.path().filename().string());
  }
  std::sort(zips.begin(), zips.end());
  std::size_t checked = 0;
  for (const std::string& zip_name : zips) {
    SCOPED_TRACE(zip_name);
    const std::string stem = zip_name.substr(0, zip_name.size() - 4);
    const std::size_t cut = stem.find('_');
    ASSERT_NE(cut, std::string::npos);
    const std::string name = stem.substr(0, cut);
    const std::string kind = stem.substr(cut + 1);
    const auto zip = ReadStoredZip(dir + "/" + zip_name);
    const auto info = nlohmann::json::parse(zip.at("info.json"));
    if (kind == "ape" || kind == "rpe") {
      // The KITTI 00 pairs (SOURCE.md): APE translation with SE(3) alignment (info.json:
      // "(with SE(3) Umeyama alignment)"); RPE translation, delta 10 m, consecutive pairs, not
      // aligned.
      ASSERT_TRUE(kitti_est.count(name)) << "no KITTI estimate known for " << name;
      const std::string files = "kitti KITTI_00_gt.txt " + kitti_est.at(name);
      const std::string cmd = kind == "ape" ? "evo_ape " + files + " -r trans_part -a"
                                            : "evo_rpe " + files + " -r trans_part -d 10 -u m";
      const EvalResult r = RunEvoCommand(cmd, cache);
      ExpectArraysMatch(r.errors, ParseNpy(zip.at("error_array.npz")), stem);
      ++checked;
    } else if (kind == "rpe-for-each") {
      // Produced by evo's rpe-for-each_demo.sh: `evo_rpe-for-each bag ROS_example.bag
      // groundtruth <est_name> --mode path --bins 10 20 30 40 50 --tols 0.1 0.1 0.1 0.1 0.1`;
      // the bins are the zip's x array (stored as seconds_from_start), the estimate its
      // est_name, the per-bin means its error_array and stats.json.
      const std::string bag = test::SharedDataPath("evo_test/ROS_example.bag");
      const io::TrajectoryTable ref = io::ReadBagTrajectory(bag, info.at("ref_name"));
      const io::TrajectoryTable est = io::ReadBagTrajectory(bag, info.at("est_name"));
      RpeForEachOptions o;
      o.bins = ParseNpy(zip.at("seconds_from_start.npz"));
      o.rel_tols.assign(o.bins.size(), 0.1);
      const RpeForEachResult r = EvaluateRpeForEach(ref, est, o);
      EXPECT_EQ(r.title, info.at("title").get<std::string>());
      ExpectArraysMatch(r.Means(), ParseNpy(zip.at("error_array.npz")), stem);
      const auto stats = nlohmann::json::parse(zip.at("stats.json"));
      const auto json = nlohmann::json::parse(RpeForEachToJson(r));
      EXPECT_EQ(stats.size(), r.bins.size());
      for (const auto& [key, value] : stats.items()) {
        ASSERT_TRUE(json.at("stats").contains(key)) << key;
        EXPECT_LE(RelativeError(json.at("stats").at(key).get<double>(), value.get<double>()), 1e-6)
            << key;
      }
      ++checked;
    } else {
      ADD_FAILURE() << "result zip of unknown kind '" << kind << "'";
    }
  }
  std::printf("[evo] %zu of %zu result zips match evo\n", checked, zips.size());
  EXPECT_EQ(checked, zips.size());
  EXPECT_EQ(zips.size(), 6u);
}

}  // namespace
}  // namespace fieldslam::eval
