// The bag of binary words on synthetic descriptors: the L1 score against its definition,
// planted clusters recovered as words, idf weights, the training cap and the edge cases.
#include "frontends/loop/binary_vocabulary.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <vector>

#include "core/error.hpp"
#include "frontends/loop/visual_place_database.hpp"

namespace fieldslam::frontends::loop {
namespace {

using Descriptors = std::vector<BinaryDescriptor>;

BinaryDescriptor RandomDescriptor(std::mt19937_64& rng) {
  BinaryDescriptor d;
  for (auto& byte : d) byte = static_cast<std::uint8_t>(rng() & 0xFFu);
  return d;
}

// `d` with `bits` distinct random bits flipped.
BinaryDescriptor Flip(BinaryDescriptor d, int bits, std::mt19937_64& rng) {
  std::set<unsigned> chosen;
  while (chosen.size() < static_cast<std::size_t>(bits)) chosen.insert(rng() % 256u);
  for (const unsigned b : chosen) d[b / 8] = static_cast<std::uint8_t>(d[b / 8] ^ (1u << (b % 8)));
  return d;
}

// A random unit-L1 vector over `words` words with about `fill` of them non-zero.
BowVector RandomVector(std::mt19937_64& rng, WordId words, double fill) {
  BowVector v;
  double total = 0.0;
  for (WordId w = 0; w < words; ++w) {
    if (static_cast<double>(rng() % 1000) >= 1000.0 * fill) continue;
    const double weight = 1.0 + static_cast<double>(rng() % 1000);
    v.push_back(BowEntry{w, weight});
    total += weight;
  }
  for (auto& e : v) e.weight /= total;
  return v;
}

TEST(BinaryVocabulary, HammingDistanceCountsBits) {
  BinaryDescriptor a{}, b{};
  EXPECT_EQ(HammingDistance(a, b), 0);
  b[0] = 0x0F;
  b[31] = 0x80;
  EXPECT_EQ(HammingDistance(a, b), 5);
  b.fill(0xFF);
  EXPECT_EQ(HammingDistance(a, b), 256);
}

TEST(BinaryVocabulary, L1ScoreIsOneMinusHalfTheL1Distance) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    const BowVector a = RandomVector(rng, 200, 0.3);
    const BowVector b = RandomVector(rng, 200, 0.3);
    std::map<WordId, double> dense;
    for (const auto& e : a) dense[e.word] += e.weight;
    for (const auto& e : b) dense[e.word] -= e.weight;
    double l1 = 0.0;
    for (const auto& [word, diff] : dense) l1 += std::abs(diff);
    EXPECT_NEAR(L1Score(a, b), 1.0 - 0.5 * l1, 1e-12);
    EXPECT_DOUBLE_EQ(L1Score(a, b), L1Score(b, a));
    EXPECT_NEAR(L1Score(a, a), 1.0, 1e-12);
  }
  const BowVector a{{1, 0.5}, {3, 0.5}};
  const BowVector b{{2, 0.25}, {4, 0.75}};
  EXPECT_EQ(L1Score(a, b), 0.0);
  EXPECT_EQ(L1Score(a, {}), 0.0);
  EXPECT_EQ(L1Score({}, {}), 0.0);
}

// 8 planted centres, 40 noisy copies of each (20 of 256 bits flipped) spread over 8 images,
// k = 16 and one level: no word mixes copies of two centres, every centre has a word, and a
// word's descriptor is the majority of its copies, about the planted centre. (k-means++ may
// seed a cluster twice, so a centre may get two words.)
TEST(BinaryVocabulary, RecoversPlantedClusters) {
  std::mt19937_64 rng(3);
  std::vector<BinaryDescriptor> centres;
  for (int c = 0; c < 8; ++c) centres.push_back(RandomDescriptor(rng));
  std::vector<Descriptors> images(8);
  std::vector<std::pair<int, BinaryDescriptor>> labelled;
  for (int c = 0; c < 8; ++c) {
    for (int copy = 0; copy < 40; ++copy) {
      const BinaryDescriptor d = Flip(centres[static_cast<std::size_t>(c)], 20, rng);
      images[static_cast<std::size_t>(copy % 8)].push_back(d);
      labelled.emplace_back(c, d);
    }
  }
  VocabularyOptions options;
  options.branching_factor = 16;
  options.depth_levels = 1;
  BinaryVocabulary vocabulary(options);
  const VocabularyTrainingReport report = vocabulary.Train(images);
  EXPECT_GE(report.words, 8u);
  EXPECT_LE(report.words, 16u);
  EXPECT_EQ(report.nodes, report.words + 1);
  EXPECT_EQ(report.images, 8u);
  EXPECT_EQ(report.descriptors, 320u);
  std::map<WordId, std::set<int>> centres_of_word;
  std::set<int> found;
  for (const auto& [c, d] : labelled) {
    centres_of_word[vocabulary.WordOf(d)].insert(c);
    found.insert(c);
  }
  for (const auto& [word, cs] : centres_of_word) EXPECT_EQ(cs.size(), 1u) << "word " << word;
  EXPECT_EQ(found.size(), 8u);
  for (int c = 0; c < 8; ++c) {
    const WordId w = vocabulary.WordOf(centres[static_cast<std::size_t>(c)]);
    EXPECT_LE(HammingDistance(vocabulary.WordDescriptor(w), centres[static_cast<std::size_t>(c)]),
              4);
  }
  // Each image holds copies of every centre: a word taking all copies of a centre is in every
  // image (weight 0); the words are at most two per centre, so few carry weight.
  EXPECT_GE(report.stop_words, 2 * 8 - report.words);
}

// idf = ln(N / n_i); the vector is tf * idf normalized to unit L1, sorted by word.
TEST(BinaryVocabulary, WeightsAreIdfAndVectorsAreUnitL1) {
  std::mt19937_64 rng(5);
  std::vector<BinaryDescriptor> centres;
  for (int c = 0; c < 4; ++c) centres.push_back(RandomDescriptor(rng));
  // Cluster c appears in images 0 .. c (cluster 3 in all four).
  std::vector<Descriptors> images(4);
  for (int c = 0; c < 4; ++c) {
    for (int i = 0; i <= c; ++i) {
      for (int copy = 0; copy < 10; ++copy) {
        images[static_cast<std::size_t>(i)].push_back(
            Flip(centres[static_cast<std::size_t>(c)], 10, rng));
      }
    }
  }
  VocabularyOptions options;
  options.branching_factor = 4;
  options.depth_levels = 1;
  BinaryVocabulary vocabulary(options);
  vocabulary.Train(images);
  ASSERT_EQ(vocabulary.size(), 4u);
  for (int c = 0; c < 4; ++c) {
    const WordId w = vocabulary.WordOf(centres[static_cast<std::size_t>(c)]);
    EXPECT_NEAR(vocabulary.WordWeight(w), std::log(4.0 / (c + 1)), 1e-12) << "cluster " << c;
  }
  // Image 0 holds all four clusters, 10 descriptors each; cluster 3 weighs 0.
  const BowVector v = vocabulary.Transform(images[0]);
  ASSERT_EQ(v.size(), 3u);
  double total = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    EXPECT_GT(v[i].weight, 0.0);
    if (i > 0) {
      EXPECT_LT(v[i - 1].word, v[i].word);
    }
    total += v[i].weight;
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
  const double sum_idf = std::log(4.0) + std::log(2.0) + std::log(4.0 / 3.0);
  const WordId w0 = vocabulary.WordOf(centres[0]);
  for (const auto& e : v) {
    if (e.word == w0) {
      EXPECT_NEAR(e.weight, std::log(4.0) / sum_idf, 1e-12);
    }
  }
}

TEST(BinaryVocabulary, TrainingIsCappedAndBoundedByTheTree) {
  std::mt19937_64 rng(11);
  std::vector<Descriptors> images(20);
  for (auto& image : images) {
    for (int i = 0; i < 500; ++i) image.push_back(RandomDescriptor(rng));
  }
  VocabularyOptions options;
  options.branching_factor = 6;
  options.depth_levels = 3;
  options.max_training_descriptors = 2000;
  BinaryVocabulary vocabulary(options);
  const VocabularyTrainingReport report = vocabulary.Train(images);
  EXPECT_EQ(report.descriptors, 10000u);
  EXPECT_EQ(report.clustered_descriptors, 2000u);
  EXPECT_LE(report.words, 216u);
  EXPECT_GT(report.words, 150u);
  EXPECT_EQ(vocabulary.size(), report.words);
}

TEST(BinaryVocabulary, FewOrEqualDescriptors) {
  std::mt19937_64 rng(13);
  // Three distinct descriptors and k = 10: one word each.
  const Descriptors three{RandomDescriptor(rng), RandomDescriptor(rng), RandomDescriptor(rng)};
  BinaryVocabulary vocabulary;
  const VocabularyTrainingReport report = vocabulary.Train({three, {}});
  EXPECT_EQ(report.words, 3u);
  EXPECT_NE(vocabulary.WordOf(three[0]), vocabulary.WordOf(three[1]));
  EXPECT_NE(vocabulary.WordOf(three[1]), vocabulary.WordOf(three[2]));
  // Two images, the words in one: idf ln 2 each; the vector of the image has three entries.
  EXPECT_NEAR(vocabulary.WordWeight(0), std::log(2.0), 1e-12);
  EXPECT_EQ(vocabulary.Transform(three).size(), 3u);
  EXPECT_TRUE(vocabulary.Transform({}).empty());

  // All descriptors equal: the root is the only word.
  BinaryVocabulary same;
  const VocabularyTrainingReport r = same.Train({Descriptors(50, three[0])});
  EXPECT_EQ(r.words, 1u);
  EXPECT_EQ(r.nodes, 1u);
}

TEST(BinaryVocabulary, UntrainedAndInvalidUse) {
  BinaryVocabulary vocabulary;
  EXPECT_FALSE(vocabulary.trained());
  EXPECT_EQ(vocabulary.size(), 0u);
  std::mt19937_64 rng(17);
  EXPECT_TRUE(vocabulary.Transform({RandomDescriptor(rng)}).empty());
  EXPECT_EQ(vocabulary.WordOf(RandomDescriptor(rng)), 0u);
  try {
    vocabulary.Train({{}, {}});
    FAIL() << "training without descriptors must throw";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kInvalidArgument);
  }
  VocabularyOptions bad;
  bad.branching_factor = 1;
  EXPECT_THROW(BinaryVocabulary{bad}, core::Error);
  VisualPlaceOptions bad_place;
  bad_place.vocabulary.depth_levels = 0;
  EXPECT_THROW(VisualPlaceDatabase{bad_place}, core::Error);
}

TEST(BinaryVocabulary, SyntheticTrainingRepeats) {
  std::mt19937_64 rng(19);
  std::vector<Descriptors> images(5);
  for (auto& image : images) {
    for (int i = 0; i < 400; ++i) image.push_back(RandomDescriptor(rng));
  }
  BinaryVocabulary a, b;
  a.Train(images);
  b.Train(images);
  ASSERT_EQ(a.size(), b.size());
  for (WordId w = 0; w < a.size(); ++w) {
    ASSERT_EQ(a.WordDescriptor(w), b.WordDescriptor(w));
    ASSERT_EQ(a.WordWeight(w), b.WordWeight(w));
  }
}

}  // namespace
}  // namespace fieldslam::frontends::loop
