#pragma once
/// A bag of binary words (Galvez-Lopez and Tardos, "Bags of Binary Words for Fast Place
/// Recognition in Image Sequences", IEEE T-RO 28(5), 2012; the DBoW2 library): a vocabulary
/// tree over 256-bit descriptors (ORB's rBRIEF) that turns the descriptors of an image into a
/// sparse weighted histogram of words, and the score that compares two histograms.
///
/// Training is hierarchical k-medians (k-majority) under the Hamming distance: the training
/// descriptors are split into `branching_factor` clusters, seeded by k-means++ (Arthur and
/// Vassilvitskii 2007, probability proportional to the squared distance to the nearest chosen
/// centre) and refined by Lloyd steps whose centre is the bitwise majority of its members; each
/// cluster is split again, down to `depth_levels` levels. The leaves are the words. A node with
/// at most k distinct descriptors gets one child per descriptor; a node whose descriptors are
/// all equal stays a leaf. The random numbers come from std::mt19937_64 seeded with `seed`
/// (its output sequence is fixed by the standard, and it is mapped to indices without the
/// library's distributions), so a training repeats exactly on every platform.
///
/// Weights are the inverse document frequency over the training images, idf_i = ln(N / n_i)
/// (N images, n_i of them containing word i; a word no training image reached counts as
/// n_i = 1). A word present in every training image weighs 0 and is left out of the vectors.
///
/// Transform: each descriptor descends from the root to the nearest child (Hamming; ties to the
/// lower child index) down to a leaf; the vector holds tf_i * idf_i per word, normalized to unit
/// L1 norm (tf's 1/n_d cancels in the normalization). Score (DBoW2's L1 score):
/// s(a, b) = 1 - 0.5 |a - b|_1, which for unit-L1 non-negative vectors equals the sum over the
/// shared words of min(a_i, b_i): 1 for equal vectors, 0 for vectors without a shared word.
///
/// Cost: training is O(N_train * k * L * max_iterations) Hamming distances plus a 256-bit
/// majority count per descriptor and iteration; N_train is capped at
/// `max_training_descriptors` (evenly spaced over all descriptors given). Transform is
/// O(n * k * L) Hamming distances for n descriptors.

#include <array>
#include <cstdint>
#include <vector>

#include "core/config.hpp"

namespace fieldslam::frontends::loop {

/// A 256-bit binary descriptor (ORB / rBRIEF), bytes in cv::ORB's order.
using BinaryDescriptor = std::array<std::uint8_t, 32>;

/// Hamming distance between two descriptors, bits (0-256).
int HammingDistance(const BinaryDescriptor& a, const BinaryDescriptor& b);

/// Index of a word (a leaf of the vocabulary tree), 0 .. size() - 1.
using WordId = std::uint32_t;

/// One non-zero entry of a bag-of-words vector.
struct BowEntry {
  WordId word = 0;    ///< The word.
  double weight = 0;  ///< tf * idf after L1 normalization, > 0.
};

/// A sparse bag-of-words vector: entries sorted by word, weights summing to 1 (empty: no word).
using BowVector = std::vector<BowEntry>;

/// DBoW2's L1 score 1 - 0.5 |a - b|_1 of two unit-L1 vectors, in [0, 1]; 0 when either is empty.
double L1Score(const BowVector& a, const BowVector& b);

/// Options of BinaryVocabulary (YAML `vocabulary:` inside the visual place section).
struct VocabularyOptions {
  int branching_factor = 10;             ///< Children per node, k.
  int depth_levels = 5;                  ///< Levels below the root, L (at most k^L words).
  int max_training_descriptors = 50000;  ///< Descriptors clustered at most (evenly spaced).
  int max_iterations = 10;               ///< Lloyd steps per node at most.
  int seed = 1;                          ///< Seed of the k-means++ seeding.

  void Visit(core::ConfigVisitor& v) {
    v.Field("branching_factor", branching_factor,
            core::Spec("", "children per vocabulary tree node (k of DBoW2)").Range(2, 64));
    v.Field("depth_levels", depth_levels,
            core::Spec("",
                       "levels of the vocabulary tree below the root (L of DBoW2); at most "
                       "branching_factor^depth_levels words, fewer where the training data runs "
                       "out")
                .Range(1, 8));
    v.Field("max_training_descriptors", max_training_descriptors,
            core::Spec("",
                       "descriptors clustered at most, evenly spaced over those given (bounds "
                       "the training time; the word weights still count every training image)")
                .Range(10, 10000000));
    v.Field("max_iterations", max_iterations,
            core::Spec("", "k-medians refinement steps per tree node at most").Range(1, 1000));
    v.Field(
        "seed", seed,
        core::Spec("", "seed of the k-means++ seeding (the same seed repeats a training)").Min(0));
  }
};

/// What a training did.
struct VocabularyTrainingReport {
  std::size_t images = 0;                 ///< Training images (documents of the idf).
  std::size_t descriptors = 0;            ///< Descriptors given.
  std::size_t clustered_descriptors = 0;  ///< Descriptors clustered (after the cap).
  std::size_t words = 0;                  ///< Leaves of the tree.
  std::size_t nodes = 0;                  ///< Nodes of the tree, root included.
  std::size_t unconverged_nodes = 0;      ///< Nodes whose k-medians stopped at max_iterations.
  std::size_t stop_words = 0;             ///< Words of weight 0 (in every training image).
};

/// A vocabulary tree of binary words with idf weights (see the file comment).
class BinaryVocabulary {
 public:
  /// An untrained vocabulary with `options`; throws a kInvalidArgument Error when they are out
  /// of range.
  explicit BinaryVocabulary(const VocabularyOptions& options = {});

  /// Trains from the descriptors of `images` (one vector per image), replacing an earlier
  /// training. Throws a kInvalidArgument Error when no image holds a descriptor.
  VocabularyTrainingReport Train(const std::vector<std::vector<BinaryDescriptor>>& images);

  /// True once trained.
  bool trained() const { return !word_weights_.empty(); }
  /// Number of words (0 before training).
  std::size_t size() const { return word_weights_.size(); }
  /// The word a descriptor falls into; 0 before training.
  WordId WordOf(const BinaryDescriptor& descriptor) const;
  /// The unit-L1 tf-idf vector of a set of descriptors; empty for no descriptors, before
  /// training, or when every descriptor falls into a word of weight 0.
  BowVector Transform(const std::vector<BinaryDescriptor>& descriptors) const;
  /// The idf weight of a word.
  double WordWeight(WordId word) const { return word_weights_.at(word); }
  /// The centre (bitwise majority of its training descriptors) of a word.
  BinaryDescriptor WordDescriptor(WordId word) const;
  /// The options.
  const VocabularyOptions& options() const { return options_; }

 private:
  using Packed = std::array<std::uint64_t, 4>;
  struct Node {
    std::uint32_t first_child = 0;  // Children are contiguous: first_child .. + num_children.
    std::uint32_t num_children = 0;
    WordId word = 0;  // Valid for leaves.
  };
  struct Trainer;

  WordId Descend(const Packed& d) const;

  VocabularyOptions options_;
  std::vector<Node> nodes_;                // nodes_[0] is the root.
  std::vector<Packed> centres_;            // Per node.
  std::vector<std::uint32_t> word_nodes_;  // Node of each word.
  std::vector<double> word_weights_;       // idf of each word.
};

}  // namespace fieldslam::frontends::loop
