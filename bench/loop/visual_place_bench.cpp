// Visual place recognition speed, 1 thread: training the vocabulary from 50 keyframes, the
// bag-of-words vector of one keyframe, and a query against 1,000 and 10,000 keyframes.
//
// Descriptors are ORB from frontends/visual's extractor with its defaults (1,000 per image) on
// KITTI 06 frames 0-50 (left and right, 1226x370) and the EuRoC V1_01 excerpt (40 images),
// extracted before any timing. The databases of 1,000 and 10,000 keyframes repeat these 142
// images, each keyframe's descriptors with 8 random bits of every descriptor flipped (so no
// two keyframes are equal); a real run has more distinct places, so the inverted file's lists
// are shorter than here and the query times are an upper bound. The query is a right image
// (not in the database) with default VisualPlaceOptions (min_age_keyframes 30, ...).
//
//   visual_place_bench [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <vector>

#include "frontends/loop/binary_vocabulary.hpp"
#include "frontends/loop/visual_place_database.hpp"
#include "frontends/visual/orb_extractor.hpp"

namespace {

using fieldslam::frontends::loop::BinaryDescriptor;
using fieldslam::frontends::loop::BinaryVocabulary;
using fieldslam::frontends::loop::VisualPlaceDatabase;
using fieldslam::frontends::loop::VisualPlaceOptions;
using Descriptors = std::vector<BinaryDescriptor>;

Descriptors Describe(const std::string& path) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  if (image.empty()) return {};
  static const fieldslam::frontends::visual::OrbExtractor extractor(
      fieldslam::frontends::visual::FeatureOptions{});
  const auto features = extractor.Extract(image);
  Descriptors out(features.descriptors.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::memcpy(out[i].data(), features.descriptors[i].data(), out[i].size());
  }
  return out;
}

struct Images {
  std::vector<Descriptors> left, right, euroc;
  bool ok() const { return left.size() == 51 && right.size() == 51; }
};

const Images& Data() {
  static const Images images = [] {
    Images out;
    const std::string root = std::string(FIELDSLAM_SHARED_DATA_DIR);
    char name[64];
    for (int i = 0; i <= 50; ++i) {
      for (int camera = 0; camera < 2; ++camera) {
        std::snprintf(name, sizeof(name), "/kitti06_stereo/sequences/06/image_%d/%06d.png", camera,
                      i);
        Descriptors d = Describe(root + name);
        if (d.empty()) return Images{};
        (camera == 0 ? out.left : out.right).push_back(std::move(d));
      }
    }
    std::vector<std::string> paths;
    const std::string euroc = root + "/euroc_v101_excerpt/mav0/cam0/data";
    if (std::filesystem::is_directory(euroc)) {
      for (const auto& e : std::filesystem::directory_iterator(euroc)) {
        paths.push_back(e.path().string());
      }
    }
    std::sort(paths.begin(), paths.end());
    for (const auto& p : paths) out.euroc.push_back(Describe(p));
    return out;
  }();
  return images;
}

// The 142 images in a fixed order: left, right, room.
std::vector<const Descriptors*> AllImages() {
  const Images& d = Data();
  std::vector<const Descriptors*> all;
  for (const auto& x : d.left) all.push_back(&x);
  for (const auto& x : d.right) all.push_back(&x);
  for (const auto& x : d.euroc) all.push_back(&x);
  return all;
}

std::vector<Descriptors> FirstLeft(int n) {
  const Images& d = Data();
  return std::vector<Descriptors>(d.left.begin(), d.left.begin() + n);
}

void BM_TrainVocabulary50Keyframes(benchmark::State& state) {
  if (!Data().ok()) {
    state.SkipWithError("shared data missing");
    return;
  }
  const std::vector<Descriptors> training = FirstLeft(50);
  std::size_t words = 0, descriptors = 0;
  for (auto _ : state) {
    BinaryVocabulary vocabulary;
    const auto report = vocabulary.Train(training);
    words = report.words;
    descriptors = report.clustered_descriptors;
    benchmark::DoNotOptimize(vocabulary.size());
  }
  state.counters["words"] = static_cast<double>(words);
  state.counters["descriptors"] = static_cast<double>(descriptors);
}
BENCHMARK(BM_TrainVocabulary50Keyframes)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_TransformKeyframe(benchmark::State& state) {
  if (!Data().ok()) {
    state.SkipWithError("shared data missing");
    return;
  }
  BinaryVocabulary vocabulary;
  vocabulary.Train(FirstLeft(50));
  const std::vector<const Descriptors*> all = AllImages();
  std::size_t k = 0, descriptors = 0;
  for (auto _ : state) {
    const Descriptors& d = *all[k % all.size()];
    benchmark::DoNotOptimize(vocabulary.Transform(d));
    descriptors += d.size();
    ++k;
  }
  state.counters["descriptors_per_keyframe"] =
      static_cast<double>(descriptors) / static_cast<double>(std::max<std::size_t>(k, 1));
}
BENCHMARK(BM_TransformKeyframe)->Unit(benchmark::kMicrosecond);

// A database of `n` keyframes (the first 50 train it), built once per size.
const VisualPlaceDatabase& Database(std::size_t n) {
  static std::map<std::size_t, VisualPlaceDatabase> built;
  if (const auto it = built.find(n); it != built.end()) return it->second;
  VisualPlaceDatabase& db = built.emplace(n, VisualPlaceOptions{}).first->second;
  const std::vector<const Descriptors*> all = AllImages();
  std::mt19937_64 rng(1);
  Descriptors noisy;
  for (std::size_t k = 0; k < n; ++k) {
    noisy = *all[k % all.size()];
    if (k >= all.size()) {
      for (BinaryDescriptor& d : noisy) {
        for (int b = 0; b < 8; ++b) {
          const unsigned bit = static_cast<unsigned>(rng() % 256u);
          d[bit / 8] = static_cast<std::uint8_t>(d[bit / 8] ^ (1u << (bit % 8)));
        }
      }
    }
    db.Add(static_cast<std::int64_t>(k), noisy);
  }
  return db;
}

void BM_Query(benchmark::State& state) {
  if (!Data().ok()) {
    state.SkipWithError("shared data missing");
    return;
  }
  const auto n = static_cast<std::size_t>(state.range(0));
  const VisualPlaceDatabase& db = Database(n);
  const Images& d = Data();
  std::size_t k = 0, scored = 0, candidates = 0;
  for (auto _ : state) {
    const auto q = db.Query(d.right[k % d.right.size()], static_cast<std::int64_t>(n + k));
    scored += q.scored_keyframes;
    candidates += q.candidates.size();
    ++k;
  }
  const double queries = static_cast<double>(std::max<std::size_t>(k, 1));
  state.counters["keyframes"] = static_cast<double>(db.size());
  state.counters["scored_per_query"] = static_cast<double>(scored) / queries;
  state.counters["candidates_per_query"] = static_cast<double>(candidates) / queries;
  state.counters["inverted_file_MB"] = static_cast<double>(db.postings()) * 8.0 / 1e6;
}
BENCHMARK(BM_Query)->Arg(1000)->Arg(10000)->Unit(benchmark::kMicrosecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
