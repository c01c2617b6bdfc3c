// Visual place recognition on real images: ORB descriptors (frontends/visual's extractor, its
// default 1,000 features) of KITTI 06 frames 0-50 (the car drives about 1.2 m per frame, 60 m
// in all, left and right camera) and of the EuRoC V1_01 excerpt (a room seen by another camera,
// which stands still), indexed by VisualPlaceDatabase with the vocabulary trained from the
// first keyframes added.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "frontends/loop/visual_place_database.hpp"
#include "frontends/visual/orb_extractor.hpp"
#include "test/support/data.hpp"

namespace fieldslam::frontends::loop {
namespace {

using Descriptors = std::vector<BinaryDescriptor>;

constexpr int kKittiFrames = 51;

Descriptors Describe(const std::string& path) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_GRAYSCALE);
  EXPECT_FALSE(image.empty()) << path;
  if (image.empty()) return {};
  static const visual::OrbExtractor extractor(visual::FeatureOptions{});
  const visual::ImageFeatures features = extractor.Extract(image);
  Descriptors out(features.descriptors.size());
  for (std::size_t i = 0; i < out.size(); ++i) {
    std::memcpy(out[i].data(), features.descriptors[i].data(), out[i].size());
  }
  return out;
}

// Frame i (0-50) of KITTI 06's camera 0 (left) or 1 (right), described on first use.
const Descriptors& Kitti(int camera, int i) {
  static std::vector<Descriptors> frames[2];
  static std::vector<bool> done[2];
  auto& cache = frames[camera];
  if (cache.empty()) {
    cache.resize(kKittiFrames);
    done[camera].assign(kKittiFrames, false);
  }
  const auto at = static_cast<std::size_t>(i);
  if (!done[camera][at]) {
    char name[64];
    std::snprintf(name, sizeof(name), "kitti06_stereo/sequences/06/image_%d/%06d.png", camera, i);
    cache[at] = Describe(test::SharedDataPath(name));
    done[camera][at] = true;
  }
  return cache[at];
}
const Descriptors& Left(int i) { return Kitti(0, i); }
const Descriptors& Right(int i) { return Kitti(1, i); }

// Left frames first .. last - 1.
std::vector<Descriptors> LeftFrames(int first, int last) {
  std::vector<Descriptors> out;
  for (int i = first; i < last; ++i) out.push_back(Left(i));
  return out;
}

// Image k (0-39, in time order) of the EuRoC excerpt's left camera, described on first use.
const Descriptors& Euroc(std::size_t k) {
  static std::vector<std::string> paths;
  static std::vector<Descriptors> cache;
  static std::vector<bool> done;
  if (paths.empty()) {
    for (const auto& e : std::filesystem::directory_iterator(
             test::SharedDataPath("euroc_v101_excerpt/mav0/cam0/data"))) {
      paths.push_back(e.path().string());
    }
    std::sort(paths.begin(), paths.end());
    cache.resize(paths.size());
    done.assign(paths.size(), false);
  }
  if (!done.at(k)) {
    cache[k] = Describe(paths[k]);
    done[k] = true;
  }
  return cache[k];
}
constexpr std::size_t kEurocFrames = 40;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Options that return every scored keyframe: the ranking itself is under test.
VisualPlaceOptions Unfiltered(int train_after_keyframes) {
  VisualPlaceOptions o;
  o.train_after_keyframes = train_after_keyframes;
  o.min_age_keyframes = 0;
  o.min_score = 0.0;
  o.min_normalized_score = 0.0;
  o.min_prior_score = 0.0;
  o.min_fraction_of_best = 0.0;
  o.max_candidates = 1000;
  return o;
}

// The right image of frame i, queried against the left images of all frames, finds frame i
// or a neighbour first, well above the frames 10 or more away (12 m; the road runs straight,
// so those still see much of the same scene). The vocabulary is trained from the first 25
// left images only: frames 25-50 check places it was not trained on.
TEST(VisualPlaceKitti, RightImageFindsItsLeftFrame) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
  VisualPlaceDatabase db(Unfiltered(25));
  for (int i = 0; i < kKittiFrames; ++i) db.Add(i, Left(i));
  ASSERT_TRUE(db.trained());
  ASSERT_EQ(db.pending(), 0u);

  int first = 0, queries = 0;
  std::vector<double> margins[2];
  for (int i = 1; i < kKittiFrames; i += 2) {
    // An id not added: every left frame is a candidate; the last one normalizes.
    const VisualPlaceQuery q = db.Query(Right(i), 1000 + i);
    ASSERT_EQ(q.status, VisualPlaceStatus::kOk) << ToString(q.status);
    ASSERT_FALSE(q.candidates.empty());
    ++queries;
    const VisualPlaceCandidate& best = q.candidates.front();
    if (std::abs(best.keyframe_id - i) <= 1) ++first;
    // The true frame is among the first three.
    bool in_top3 = false;
    for (std::size_t r = 0; r < std::min<std::size_t>(3, q.candidates.size()); ++r) {
      in_top3 = in_top3 || std::abs(q.candidates[r].keyframe_id - i) <= 1;
    }
    EXPECT_TRUE(in_top3) << "frame " << i << ": first " << best.keyframe_id;
    double far = 0.0;
    for (const VisualPlaceCandidate& c : q.candidates) {
      if (std::abs(c.keyframe_id - i) >= 10) far = std::max(far, c.score);
    }
    double own = 0.0;
    for (const VisualPlaceCandidate& c : q.candidates) {
      if (c.keyframe_id == i) own = c.score;
    }
    margins[i < 25 ? 0 : 1].push_back(own / far);
    EXPECT_NEAR(best.normalized_score, best.score / q.prior_score, 1e-12);
  }
  std::printf(
      "right image -> left frames: first within +-1 frame %d of %d; own score / best far score: "
      "median %.2f (min %.2f) on trained frames, %.2f (min %.2f) on the others\n",
      first, queries, Median(margins[0]), *std::min_element(margins[0].begin(), margins[0].end()),
      Median(margins[1]), *std::min_element(margins[1].begin(), margins[1].end()));
  EXPECT_GE(first, queries - 2);
  for (int part = 0; part < 2; ++part) {
    EXPECT_GT(Median(margins[part]), 1.3);
    EXPECT_GT(*std::min_element(margins[part].begin(), margins[part].end()), 1.0);
  }
}

// A drive past the even frames, elsewhere (the EuRoC room) for 40 keyframes, then back along
// the odd frames, with the default thresholds, each keyframe queried and then added as a
// frontend does: the revisit finds the neighbouring even frame first; the room finds no road
// frame; an image seen again at the end finds itself.
TEST(VisualPlaceKitti, RevisitAfterAnotherPlaceIsRankedFirst) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
  FIELDSLAM_REQUIRE_SHARED_DATA("euroc_v101_excerpt/mav0/cam0");
  VisualPlaceOptions options;
  options.train_after_keyframes = 26;  // The first pass.
  VisualPlaceDatabase db(options);

  for (int i = 0; i < kKittiFrames; i += 2) {
    EXPECT_EQ(db.Query(Left(i), i).status,
              db.trained() ? VisualPlaceStatus::kOk : VisualPlaceStatus::kNotTrained);
    db.Add(i, Left(i));
  }
  ASSERT_TRUE(db.trained());

  // The room: never a road frame (the static camera finds its own earlier frames once they
  // are min_age_keyframes old). The margin: the best road frame's normalized score.
  int room_road_candidates = 0;
  double road_eta = 0.0;
  for (std::size_t k = 0; k < kEurocFrames; ++k) {
    const auto id = static_cast<std::int64_t>(100 + k);
    const VisualPlaceQuery q = db.Query(Euroc(k), id);
    db.Add(id, Euroc(k));
    if (k == 0) continue;  // Its previous keyframe is on the road.
    EXPECT_EQ(q.status, VisualPlaceStatus::kOk) << ToString(q.status);
    for (const VisualPlaceCandidate& c : q.candidates) {
      if (c.keyframe_id < 100) ++room_road_candidates;
    }
    const BowVector v = db.vocabulary().Transform(Euroc(k));
    for (int j = 0; j < kKittiFrames; j += 2) {
      const double s = L1Score(v, db.vocabulary().Transform(Left(j)));
      road_eta = std::max(road_eta, s / q.prior_score);
    }
  }
  EXPECT_EQ(room_road_candidates, 0);
  EXPECT_LT(road_eta, options.min_normalized_score);

  // The way back: the neighbouring even frame first; the room rarely a candidate.
  int revisits = 0, found_first = 0, room_candidates = 0;
  std::vector<double> eta;
  for (int i = 1; i < kKittiFrames; i += 2) {
    const std::int64_t id = 200 + i;
    const VisualPlaceQuery q = db.Query(Left(i), id);
    db.Add(id, Left(i));
    ++revisits;
    ASSERT_EQ(q.status, VisualPlaceStatus::kOk) << "frame " << i;
    ASSERT_FALSE(q.candidates.empty()) << "frame " << i;
    const VisualPlaceCandidate& best = q.candidates.front();
    if (best.keyframe_id == i - 1 || best.keyframe_id == i + 1) ++found_first;
    eta.push_back(best.normalized_score);
    for (const VisualPlaceCandidate& c : q.candidates) {
      EXPECT_LT(c.keyframe_id, 200) << "the way back is not old enough yet";
      if (c.keyframe_id >= 100) ++room_candidates;
    }
  }
  std::printf(
      "room: best road frame's normalized score %.2f; way back: the neighbouring even frame "
      "first in %d of %d (normalized score median %.2f), %d room candidates\n",
      road_eta, found_first, revisits, Median(eta), room_candidates);
  EXPECT_GE(found_first, revisits - 2);
  EXPECT_LE(room_candidates, 3);

  // The image of frame 10, queried again much later, finds frame 10 (score about 1).
  const VisualPlaceQuery again = db.Query(Left(10), 1000);
  ASSERT_EQ(again.status, VisualPlaceStatus::kOk);
  ASSERT_FALSE(again.candidates.empty());
  EXPECT_EQ(again.candidates.front().keyframe_id, 10);
  EXPECT_NEAR(again.candidates.front().score, 1.0, 1e-6);
}

// Images of another place and camera score well below the same place: the room against the
// road, beside the road's right images against their own left images.
TEST(VisualPlaceKitti, ADifferentPlaceScoresLow) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
  FIELDSLAM_REQUIRE_SHARED_DATA("euroc_v101_excerpt/mav0/cam0");
  BinaryVocabulary vocabulary;
  vocabulary.Train(LeftFrames(0, 25));
  // Road frames the vocabulary was not trained on, their right images, every other room image.
  std::vector<BowVector> road;
  std::vector<double> same, other;
  for (int i = 26; i < kKittiFrames; i += 2) {
    road.push_back(vocabulary.Transform(Left(i)));
    same.push_back(L1Score(vocabulary.Transform(Right(i)), road.back()));
  }
  for (std::size_t k = 0; k < kEurocFrames; k += 2) {
    const BowVector v = vocabulary.Transform(Euroc(k));
    for (const BowVector& r : road) other.push_back(L1Score(v, r));
  }
  const double other_max = *std::max_element(other.begin(), other.end());
  std::printf("L1 score: same place median %.3f (min %.3f); room vs road median %.3f, max %.3f\n",
              Median(same), *std::min_element(same.begin(), same.end()), Median(other), other_max);
  EXPECT_LT(Median(other), 0.7 * Median(same));
  EXPECT_LT(other_max, Median(same));
}

// Two trainings from the same images give the same words, weights and query results; another
// seed gives other words.
TEST(VisualPlaceKitti, TrainingIsDeterministic) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
  const std::vector<Descriptors> training = LeftFrames(0, 10);
  BinaryVocabulary a, b;
  const VocabularyTrainingReport ra = a.Train(training);
  const VocabularyTrainingReport rb = b.Train(training);
  ASSERT_EQ(ra.words, rb.words);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GT(a.size(), 1000u);
  for (WordId w = 0; w < a.size(); ++w) {
    ASSERT_EQ(a.WordDescriptor(w), b.WordDescriptor(w)) << "word " << w;
    ASSERT_EQ(a.WordWeight(w), b.WordWeight(w)) << "word " << w;
  }
  const BowVector va = a.Transform(Left(20));
  const BowVector vb = b.Transform(Left(20));
  ASSERT_EQ(va.size(), vb.size());
  for (std::size_t i = 0; i < va.size(); ++i) {
    EXPECT_EQ(va[i].word, vb[i].word);
    EXPECT_EQ(va[i].weight, vb[i].weight);
  }

  VocabularyOptions other;
  other.seed = 2;
  BinaryVocabulary c(other);
  c.Train(training);
  bool differs = c.size() != a.size();
  for (WordId w = 0; !differs && w < a.size(); ++w) {
    differs = a.WordDescriptor(w) != c.WordDescriptor(w);
  }
  EXPECT_TRUE(differs);

  // Two databases fed the same keyframes answer alike.
  VisualPlaceOptions o = Unfiltered(10);
  VisualPlaceDatabase da(o), db(o);
  for (int i = 0; i < 20; ++i) {
    da.Add(i, Left(i));
    db.Add(i, Left(i));
  }
  const VisualPlaceQuery qa = da.Query(Left(25), 25);
  const VisualPlaceQuery qb = db.Query(Left(25), 25);
  ASSERT_EQ(qa.candidates.size(), qb.candidates.size());
  for (std::size_t i = 0; i < qa.candidates.size(); ++i) {
    EXPECT_EQ(qa.candidates[i].keyframe_id, qb.candidates[i].keyframe_id);
    EXPECT_EQ(qa.candidates[i].score, qb.candidates[i].score);
  }
}

// Before training a query finds nothing (kNotTrained); keyframes without descriptors are kept
// and never found; a query without descriptors yields kNoWords; an id added twice is an error.
TEST(VisualPlaceKitti, EmptyDescriptorsAndQueriesBeforeTraining) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
  VisualPlaceOptions o = Unfiltered(5);
  o.min_training_descriptors = 4001;
  VisualPlaceDatabase db(o);
  const VisualPlaceQuery before = db.Query(Left(0), 0);
  EXPECT_EQ(before.status, VisualPlaceStatus::kNotTrained);
  EXPECT_TRUE(before.candidates.empty());
  EXPECT_EQ(db.Query({}, 0).status, VisualPlaceStatus::kNotTrained);

  // Five keyframes, one of them empty: fewer than 4,000 descriptors, so training waits.
  db.Add(0, {});
  for (int i = 1; i <= 4; ++i) {
    EXPECT_FALSE(db.Add(i, Left(i)).trained_now);
  }
  EXPECT_FALSE(db.trained());
  EXPECT_EQ(db.pending(), 5u);
  EXPECT_EQ(db.Query(Left(3), 3).status, VisualPlaceStatus::kNotTrained);
  const VisualPlaceAddResult sixth = db.Add(5, Left(5));
  EXPECT_TRUE(sixth.trained_now);
  EXPECT_TRUE(sixth.indexed);
  EXPECT_GT(sixth.words, 100u);
  EXPECT_EQ(sixth.training.images, 6u);
  EXPECT_TRUE(db.trained());
  EXPECT_EQ(db.pending(), 0u);

  // The keyframes added before training were indexed: frame 3's right image finds frame 3 or a
  // neighbour first.
  // (Its left image again would not be a fair query: each of its descriptors can be a word of
  // its own in a tree trained from so few, so frame 2, also trained on, shares no word with it.)
  const VisualPlaceQuery self = db.Query(Right(3), 3);
  ASSERT_EQ(self.status, VisualPlaceStatus::kOk);
  ASSERT_FALSE(self.candidates.empty());
  EXPECT_LE(std::abs(self.candidates.front().keyframe_id - 3), 1);
  for (const VisualPlaceCandidate& c : self.candidates) EXPECT_NE(c.keyframe_id, 0);

  EXPECT_EQ(db.Query({}, 6).status, VisualPlaceStatus::kNoWords);
  const VisualPlaceAddResult empty = db.Add(6, {});
  EXPECT_TRUE(empty.indexed);
  EXPECT_EQ(empty.words, 0u);
  // The keyframe before 7 is empty: nothing to normalize with.
  EXPECT_EQ(db.Query(Left(7), 7).status, VisualPlaceStatus::kLowPriorScore);
  // The first keyframe has no previous one.
  EXPECT_EQ(db.Query(Left(0), 0).status, VisualPlaceStatus::kNoPrevious);

  try {
    db.Add(3, Left(3));
    FAIL() << "a keyframe id added twice must be an error";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kInvalidArgument);
  }
}

// Candidates are only keyframes added at least min_age_keyframes before the query keyframe,
// within the thresholds and the candidate limit, best first.
TEST(VisualPlaceKitti, AgeScoreAndCountLimits) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
  VisualPlaceOptions o = Unfiltered(20);
  o.min_age_keyframes = 10;
  o.max_candidates = 4;
  VisualPlaceDatabase db(o);
  for (int i = 0; i < 36; ++i) db.Add(1000 + i, Left(i));
  // Keyframe 1030 was added 31st: candidates are the 21 first ones (positions 0-20).
  const VisualPlaceQuery q = db.Query(Left(30), 1030);
  ASSERT_EQ(q.status, VisualPlaceStatus::kOk);
  ASSERT_EQ(q.candidates.size(), 4u);
  EXPECT_EQ(q.candidates.front().keyframe_id, 1020);  // The newest allowed, 12 m back.
  for (std::size_t r = 0; r < q.candidates.size(); ++r) {
    EXPECT_LE(q.candidates[r].keyframe_id, 1020);
    if (r > 0) {
      EXPECT_GE(q.candidates[r - 1].score, q.candidates[r].score);
    }
  }
  EXPECT_EQ(q.scored_keyframes, 21u);
  // An id not added is aged as if added next (the 37th): the first 27 are candidates.
  const VisualPlaceQuery next = db.Query(Left(30), 5000);
  EXPECT_EQ(next.scored_keyframes, 27u);
  for (const VisualPlaceCandidate& c : next.candidates) EXPECT_LE(c.keyframe_id, 1026);

  // A threshold above the best score leaves no candidate.
  VisualPlaceOptions strict = o;
  strict.min_score = q.candidates.front().score + 1e-9;
  VisualPlaceDatabase db2(strict);
  for (int i = 0; i < 36; ++i) db2.Add(1000 + i, Left(i));
  const VisualPlaceQuery none = db2.Query(Left(30), 1030);
  EXPECT_EQ(none.status, VisualPlaceStatus::kOk);
  EXPECT_TRUE(none.candidates.empty());
  EXPECT_EQ(none.scored_keyframes, 21u);
}

}  // namespace
}  // namespace fieldslam::frontends::loop
