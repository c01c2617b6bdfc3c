#include "frontends/loop/binary_vocabulary.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include "core/error.hpp"

namespace fieldslam::frontends::loop {

namespace {

using Packed = std::array<std::uint64_t, 4>;

Packed Pack(const BinaryDescriptor& d) {
  Packed p;
  std::memcpy(p.data(), d.data(), sizeof(p));
  return p;
}

// Bit counting by SWAR: the build targets baseline x86-64, where __builtin_popcountll is a
// library call (3x slower on the bench machine) instead of the POPCNT instruction.
int Hamming(const Packed& a, const Packed& b) {
  std::uint64_t bytes = 0;  // Per byte, the bits set in that byte of the four words (<= 32).
  for (std::size_t i = 0; i < 4; ++i) {
    std::uint64_t x = a[i] ^ b[i];
    x = x - ((x >> 1) & 0x5555555555555555ULL);
    x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
    bytes += (x + (x >> 4)) & 0x0F0F0F0F0F0F0F0FULL;
  }
  // To 16-bit lanes before the horizontal sum, which reaches 256.
  const std::uint64_t lanes =
      (bytes & 0x00FF00FF00FF00FFULL) + ((bytes >> 8) & 0x00FF00FF00FF00FFULL);
  return static_cast<int>((lanes * 0x0001000100010001ULL) >> 48);
}

// Index of the centre nearest to d among centres[first, first + count); ties to the lower index.
std::uint32_t Nearest(const std::vector<Packed>& centres, std::size_t first, std::size_t count,
                      const Packed& d) {
  std::uint32_t best = 0;
  int best_distance = 257;
  for (std::size_t c = 0; c < count; ++c) {
    const int distance = Hamming(centres[first + c], d);
    if (distance < best_distance) {
      best_distance = distance;
      best = static_cast<std::uint32_t>(c);
    }
  }
  return best;
}

void CheckOptions(const VocabularyOptions& o) {
  auto fail = [](const std::string& what) {
    core::ThrowInvalidArgument("BinaryVocabulary: " + what);
  };
  if (o.branching_factor < 2 || o.branching_factor > 64) fail("branching_factor not in [2, 64]");
  if (o.depth_levels < 1 || o.depth_levels > 8) fail("depth_levels not in [1, 8]");
  if (o.max_training_descriptors < 10) fail("max_training_descriptors below 10");
  if (o.max_iterations < 1) fail("max_iterations below 1");
  if (o.seed < 0) fail("seed below 0");
}

}  // namespace

int HammingDistance(const BinaryDescriptor& a, const BinaryDescriptor& b) {
  return Hamming(Pack(a), Pack(b));
}

double L1Score(const BowVector& a, const BowVector& b) {
  // For unit-L1 non-negative vectors |a - b|_1 = 2 - 2 sum_shared min(a_i, b_i), so the score
  // needs only the shared words (DBoW2's L1Scoring computes the same from the shared words).
  double shared = 0.0;
  auto ia = a.begin();
  auto ib = b.begin();
  while (ia != a.end() && ib != b.end()) {
    if (ia->word < ib->word) {
      ++ia;
    } else if (ib->word < ia->word) {
      ++ib;
    } else {
      shared += std::min(ia->weight, ib->weight);
      ++ia;
      ++ib;
    }
  }
  return std::clamp(shared, 0.0, 1.0);
}

// The clustering state of one training: the clustered descriptors and the random generator,
// building the tree of the vocabulary it was made for.
struct BinaryVocabulary::Trainer {
  BinaryVocabulary& vocabulary;
  const std::vector<Packed>& data;
  std::mt19937_64 rng;
  std::size_t unconverged = 0;

  // A uniform integer in [0, n), n > 0, from the generator's raw output (the standard fixes
  // mt19937_64's sequence but not its distributions).
  std::uint64_t Below(std::uint64_t n) { return rng() % n; }

  // k-means++ seeds among `members`: at most k, fewer when fewer distinct descriptors exist.
  std::vector<Packed> Seed(const std::vector<std::uint32_t>& members, std::size_t k) {
    std::vector<Packed> seeds;
    seeds.push_back(data[members[Below(members.size())]]);
    std::vector<std::uint64_t> d2(members.size());
    for (std::size_t i = 0; i < members.size(); ++i) {
      const auto d = static_cast<std::uint64_t>(Hamming(data[members[i]], seeds.back()));
      d2[i] = d * d;
    }
    while (seeds.size() < k) {
      std::uint64_t total = 0;
      for (const std::uint64_t v : d2) total += v;
      if (total == 0) break;  // Every member equals a seed.
      std::uint64_t r = Below(total);
      std::size_t pick = 0;
      while (r >= d2[pick]) {
        r -= d2[pick];
        ++pick;
      }
      seeds.push_back(data[members[pick]]);
      for (std::size_t i = 0; i < members.size(); ++i) {
        const auto d = static_cast<std::uint64_t>(Hamming(data[members[i]], seeds.back()));
        d2[i] = std::min(d2[i], d * d);
      }
    }
    return seeds;
  }

  // Bitwise majority of each cluster; a cluster without members keeps its centre.
  void Majority(const std::vector<std::uint32_t>& members, const std::vector<std::uint32_t>& label,
                std::vector<Packed>* centres) const {
    const std::size_t k = centres->size();
    std::vector<std::uint32_t> ones(k * 256, 0);
    std::vector<std::uint32_t> count(k, 0);
    for (std::size_t i = 0; i < members.size(); ++i) {
      const Packed& d = data[members[i]];
      std::uint32_t* row = &ones[label[i] * 256];
      ++count[label[i]];
      for (int lane = 0; lane < 4; ++lane) {
        const std::uint64_t w = d[static_cast<std::size_t>(lane)];
        for (int bit = 0; bit < 64; ++bit) {
          row[lane * 64 + bit] += static_cast<std::uint32_t>((w >> bit) & 1U);
        }
      }
    }
    for (std::size_t c = 0; c < k; ++c) {
      if (count[c] == 0) continue;
      Packed centre{0, 0, 0, 0};
      const std::uint32_t* row = &ones[c * 256];
      for (int lane = 0; lane < 4; ++lane) {
        for (int bit = 0; bit < 64; ++bit) {
          if (2 * row[lane * 64 + bit] > count[c]) {
            centre[static_cast<std::size_t>(lane)] |= std::uint64_t{1} << bit;
          }
        }
      }
      (*centres)[c] = centre;
    }
  }

  // k-medians of `members`: the centres and each centre's members (clusters left empty are
  // dropped). Members are assigned to their nearest final centre, as Transform descends.
  void Cluster(const std::vector<std::uint32_t>& members, std::vector<Packed>* centres,
               std::vector<std::vector<std::uint32_t>>* clusters) {
    const auto k = static_cast<std::size_t>(vocabulary.options_.branching_factor);
    std::vector<Packed> c = Seed(members, k);
    std::vector<std::uint32_t> label(members.size(), 0), previous;
    auto assign = [&] {
      for (std::size_t i = 0; i < members.size(); ++i) {
        label[i] = Nearest(c, 0, c.size(), data[members[i]]);
      }
    };
    bool converged = false;
    for (int iteration = 0; iteration < vocabulary.options_.max_iterations; ++iteration) {
      assign();
      if (label == previous) {
        converged = true;
        break;
      }
      Majority(members, label, &c);
      previous = label;
    }
    if (!converged) {
      assign();
      if (label != previous) ++unconverged;
    }
    std::vector<std::vector<std::uint32_t>> by_centre(c.size());
    for (std::size_t i = 0; i < members.size(); ++i) by_centre[label[i]].push_back(members[i]);
    centres->clear();
    clusters->clear();
    for (std::size_t j = 0; j < c.size(); ++j) {
      if (by_centre[j].empty()) continue;
      centres->push_back(c[j]);
      clusters->push_back(std::move(by_centre[j]));
    }
  }

  // Splits node `node` (holding `members`) at depth `level`, recursively.
  void Split(std::uint32_t node, const std::vector<std::uint32_t>& members, int level) {
    if (level >= vocabulary.options_.depth_levels || members.size() <= 1) return;
    std::vector<Packed> centres;
    std::vector<std::vector<std::uint32_t>> clusters;
    Cluster(members, &centres, &clusters);
    if (centres.size() < 2) return;  // All members equal: the node is a word.
    const auto first = static_cast<std::uint32_t>(vocabulary.nodes_.size());
    vocabulary.nodes_[node].first_child = first;
    vocabulary.nodes_[node].num_children = static_cast<std::uint32_t>(centres.size());
    for (const Packed& centre : centres) {
      vocabulary.nodes_.push_back(Node{});
      vocabulary.centres_.push_back(centre);
    }
    for (std::size_t j = 0; j < clusters.size(); ++j) {
      Split(first + static_cast<std::uint32_t>(j), clusters[j], level + 1);
    }
  }
};

BinaryVocabulary::BinaryVocabulary(const VocabularyOptions& options) : options_(options) {
  CheckOptions(options_);
}

VocabularyTrainingReport BinaryVocabulary::Train(
    const std::vector<std::vector<BinaryDescriptor>>& images) {
  VocabularyTrainingReport report;
  report.images = images.size();
  for (const auto& image : images) report.descriptors += image.size();
  if (report.descriptors == 0) {
    core::ThrowInvalidArgument("BinaryVocabulary::Train: no descriptor in " +
                               std::to_string(images.size()) + " training images");
  }

  // Evenly spaced over all descriptors, so every image contributes in proportion.
  const auto cap = static_cast<std::size_t>(options_.max_training_descriptors);
  const std::size_t n = std::min(report.descriptors, cap);
  std::vector<Packed> data;
  data.reserve(n);
  {
    std::size_t flat = 0, next = 0;
    for (const auto& image : images) {
      for (const BinaryDescriptor& d : image) {
        // The j-th kept descriptor is the floor(j * total / n)-th one.
        if (data.size() < n && flat == next) {
          data.push_back(Pack(d));
          next = (data.size() * report.descriptors) / n;
        }
        ++flat;
      }
    }
  }
  report.clustered_descriptors = data.size();

  nodes_.assign(1, Node{});
  // The root's centre is only read when the root is the only word: then every clustered
  // descriptor equals data[0].
  centres_.assign(1, data.front());
  word_nodes_.clear();
  word_weights_.clear();
  Trainer trainer{*this, data, std::mt19937_64(static_cast<std::uint64_t>(options_.seed)), 0};
  std::vector<std::uint32_t> all(data.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  trainer.Split(0, all, 0);
  report.unconverged_nodes = trainer.unconverged;
  report.nodes = nodes_.size();

  // Words in node order (depth first, children in cluster order).
  for (std::uint32_t i = 0; i < nodes_.size(); ++i) {
    if (nodes_[i].num_children == 0) {
      nodes_[i].word = static_cast<WordId>(word_nodes_.size());
      word_nodes_.push_back(i);
    }
  }
  report.words = word_nodes_.size();

  // idf over every training image (all of its descriptors, not only the clustered ones).
  std::vector<std::uint32_t> documents(word_nodes_.size(), 0);
  std::vector<std::uint32_t> last_image(word_nodes_.size(), 0);
  for (std::size_t i = 0; i < images.size(); ++i) {
    const auto tag = static_cast<std::uint32_t>(i + 1);
    for (const BinaryDescriptor& d : images[i]) {
      const WordId w = Descend(Pack(d));
      if (last_image[w] != tag) {
        last_image[w] = tag;
        ++documents[w];
      }
    }
  }
  const auto N = static_cast<double>(images.size());
  word_weights_.resize(word_nodes_.size());
  for (std::size_t w = 0; w < word_nodes_.size(); ++w) {
    word_weights_[w] = std::log(N / static_cast<double>(std::max<std::uint32_t>(documents[w], 1)));
    if (word_weights_[w] <= 0.0) {
      word_weights_[w] = 0.0;
      ++report.stop_words;
    }
  }
  return report;
}

WordId BinaryVocabulary::Descend(const Packed& d) const {
  std::uint32_t node = 0;
  while (nodes_[node].num_children > 0) {
    const Node& n = nodes_[node];
    node = n.first_child + Nearest(centres_, n.first_child, n.num_children, d);
  }
  return nodes_[node].word;
}

WordId BinaryVocabulary::WordOf(const BinaryDescriptor& descriptor) const {
  if (!trained()) return 0;
  return Descend(Pack(descriptor));
}

BowVector BinaryVocabulary::Transform(const std::vector<BinaryDescriptor>& descriptors) const {
  BowVector v;
  if (!trained() || descriptors.empty()) return v;
  std::vector<WordId> words;
  words.reserve(descriptors.size());
  for (const BinaryDescriptor& d : descriptors) {
    const WordId w = Descend(Pack(d));
    if (word_weights_[w] > 0.0) words.push_back(w);
  }
  std::sort(words.begin(), words.end());
  double total = 0.0;
  for (std::size_t i = 0; i < words.size();) {
    std::size_t j = i;
    while (j < words.size() && words[j] == words[i]) ++j;
    const double weight = static_cast<double>(j - i) * word_weights_[words[i]];
    v.push_back(BowEntry{words[i], weight});
    total += weight;
    i = j;
  }
  for (BowEntry& e : v) e.weight /= total;
  return v;
}

BinaryDescriptor BinaryVocabulary::WordDescriptor(WordId word) const {
  const Packed& p = centres_.at(word_nodes_.at(word));
  BinaryDescriptor d;
  std::memcpy(d.data(), p.data(), sizeof(p));
  return d;
}

}  // namespace fieldslam::frontends::loop
