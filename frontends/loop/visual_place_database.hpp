#pragma once
/// Visual place recognition over keyframes: which earlier keyframes look like this one, found
/// from the appearance of their ORB descriptors alone, so that a loop is proposed however far
/// the estimate has drifted (a proximity search needs the drift below its radius).
///
/// The vocabulary (binary_vocabulary.hpp) is trained from the data at hand: once
/// `train_after_keyframes` keyframes holding at least `min_training_descriptors` descriptors
/// were added, their descriptors train it inside that Add (on the caller's thread; its cost is
/// in bench/BENCHMARK.md), and they are transformed and indexed; from then on every keyframe is
/// transformed when it is added and its raw descriptors are not kept.
///
/// There is no retraining. A retraining renumbers every word, so every stored keyframe would
/// have to be transformed again from descriptors kept for it (32 kB per keyframe of 1,000
/// descriptors, 320 MB at 10,000 keyframes), and scores before and after it would not be
/// comparable against one threshold. A tree trained on one scene still quantizes another (every
/// descriptor reaches a leaf); the tests check retrieval on images it was not trained on.
///
/// Trained from tens of images, the tree has about as many leaves as training descriptors, so
/// a later descriptor falls into the word of about its nearest training descriptor. Keyframes
/// added after the training find the training keyframes and one another; two training
/// keyframes share few words (each of their descriptors may be a word of its own), so the
/// score between two of them is near 0. Queries come from the keyframes added after training.
///
/// Query (DBoW2's loop detector, Galvez-Lopez and Tardos 2012, section V): the query's vector
/// is scored against the stored keyframes through an inverted file (per word, the keyframes
/// holding it with their weight), so the cost is the length of the lists of the query's words.
/// Candidates are the keyframes added at least `min_age_keyframes` before the query keyframe.
/// A raw score s depends on the scene (texture, how many words an image has), so it is
/// normalized by the query's score against the keyframe added just before it: eta = s /
/// s_prior, where s_prior must reach `min_prior_score` (else the query yields nothing: the
/// normalizer is noise). Candidates need s >= `min_score`, eta >= `min_normalized_score` and s
/// >= `min_fraction_of_best` times the best candidate's s (ORB-SLAM2's KeyFrameDatabase keeps
/// those within 0.75 of the best: such a vocabulary gives unrelated images a score well above
/// 0, and the cut drops them where the place is found); at most `max_candidates` are returned,
/// by score, ties to the older keyframe. Answers are deterministic.

#include <cstdint>
#include <unordered_map>
#include <vector>

#include "core/config.hpp"
#include "frontends/loop/binary_vocabulary.hpp"

namespace fieldslam::frontends::loop {

/// Options of VisualPlaceDatabase (YAML section of the visual place index).
struct VisualPlaceOptions {
  VocabularyOptions vocabulary;         ///< The vocabulary tree.
  int train_after_keyframes = 50;       ///< Keyframes whose descriptors train the vocabulary.
  int min_training_descriptors = 5000;  ///< Training waits for at least this many descriptors.
  int min_age_keyframes = 30;           ///< Candidates are at least this many keyframes older.
  double min_score = 0.03;              ///< Smallest raw L1 score of a candidate, 1.
  double min_normalized_score = 0.3;    ///< Smallest score / prior score of a candidate, 1.
  double min_prior_score = 0.005;       ///< Smallest score against the previous keyframe, 1.
  double min_fraction_of_best = 0.75;   ///< Candidates score at least this times the best, 1.
  int max_candidates = 5;               ///< Candidates returned at most.

  void Visit(core::ConfigVisitor& v) {
    v.Section("vocabulary", vocabulary,
              "the bag of binary words, trained from the first keyframes' descriptors");
    v.Field("train_after_keyframes", train_after_keyframes,
            core::Spec("",
                       "the vocabulary is trained from the descriptors of this many first "
                       "keyframes (earlier queries find nothing)")
                .Range(1, 100000));
    v.Field("min_training_descriptors", min_training_descriptors,
            core::Spec("",
                       "training waits for more keyframes while those added hold fewer "
                       "descriptors than this")
                .Range(1, 10000000));
    v.Field("min_age_keyframes", min_age_keyframes,
            core::Spec("",
                       "loop candidates are keyframes added at least this many keyframes before "
                       "the query (0 also returns the query keyframe itself)")
                .Range(0, 1000000));
    v.Field("min_score", min_score,
            core::Spec("", "smallest raw L1 bag-of-words score of a candidate").Range(0.0, 1.0));
    v.Field("min_normalized_score", min_normalized_score,
            core::Spec("",
                       "smallest score of a candidate divided by the query's score against the "
                       "keyframe added before it (alpha of DBoW2's loop detector)")
                .Min(0.0));
    v.Field("min_prior_score", min_prior_score,
            core::Spec("",
                       "a query whose score against the keyframe added before it is lower "
                       "yields no candidate (the normalization would amplify noise)")
                .Range(0.0, 1.0));
    v.Field("min_fraction_of_best", min_fraction_of_best,
            core::Spec("",
                       "candidates scoring below this fraction of the query's best candidate are "
                       "dropped (ORB-SLAM2's loop detector keeps 0.75 of the best)")
                .Range(0.0, 1.0));
    v.Field("max_candidates", max_candidates,
            core::Spec("", "candidates returned per query at most").Range(1, 1000));
  }
};

/// One earlier keyframe that looks like the query.
struct VisualPlaceCandidate {
  std::int64_t keyframe_id = -1;  ///< The stored keyframe.
  double score = 0.0;             ///< L1 score against the query, 1.
  double normalized_score = 0.0;  ///< score / prior score, 1.
};

/// Why a query returned what it did.
enum class VisualPlaceStatus {
  kOk,             ///< Scored (candidates may still be empty: none passed the thresholds).
  kNotTrained,     ///< The vocabulary is not trained yet.
  kNoWords,        ///< The query's descriptors gave an empty vector (none, or only stop words).
  kNoPrevious,     ///< No keyframe before the query keyframe to normalize with.
  kLowPriorScore,  ///< The score against the previous keyframe is below min_prior_score.
};

/// Short lower-case name of a status ("ok", "not trained", ...).
const char* ToString(VisualPlaceStatus status);

/// The result of a query, ranked.
struct VisualPlaceQuery {
  VisualPlaceStatus status = VisualPlaceStatus::kNotTrained;  ///< See VisualPlaceStatus.
  std::vector<VisualPlaceCandidate> candidates;  ///< Best first (score, then the older keyframe).
  double prior_score = 0.0;          ///< Score against the keyframe added before the query, 1.
  std::size_t scored_keyframes = 0;  ///< Old enough keyframes sharing a word with the query.
  std::size_t words = 0;             ///< Non-zero words of the query's vector.
};

/// What Add did.
struct VisualPlaceAddResult {
  bool trained_now = false;  ///< This keyframe completed the training set.
  bool indexed = false;      ///< The keyframe is in the inverted file (false: awaits training).
  std::size_t words = 0;     ///< Non-zero words of its vector (0 while awaiting training).
  VocabularyTrainingReport training;  ///< The training's report when trained_now.
};

/// The keyframes' bags of words and their inverted file (see the file comment).
class VisualPlaceDatabase {
 public:
  /// An empty database; throws a kInvalidArgument Error when the options (the vocabulary's
  /// included) are out of range.
  explicit VisualPlaceDatabase(const VisualPlaceOptions& options = {});

  /// Adds a keyframe's descriptors (may be empty). Keyframes are aged in the order they are
  /// added. Throws kInvalidArgument when `keyframe_id` was added before.
  VisualPlaceAddResult Add(std::int64_t keyframe_id,
                           const std::vector<BinaryDescriptor>& descriptors);

  /// The earlier keyframes that look like `descriptors`, seen at keyframe `keyframe_id`: if
  /// that keyframe was added, it is aged by its position (only keyframes added at least
  /// min_age_keyframes before it are candidates, the one added just before it normalizes);
  /// otherwise as if it were added next. Before training: status kNotTrained, no candidates.
  VisualPlaceQuery Query(const std::vector<BinaryDescriptor>& descriptors,
                         std::int64_t keyframe_id) const;

  /// True once the vocabulary is trained.
  bool trained() const { return vocabulary_.trained(); }
  /// Keyframes added.
  std::size_t size() const { return ids_.size(); }
  /// Keyframes awaiting the training.
  std::size_t pending() const { return pending_.size(); }
  /// Entries of the inverted file (one per word of each indexed keyframe, 8 bytes each).
  std::size_t postings() const { return postings_; }
  /// The vocabulary (untrained before the training).
  const BinaryVocabulary& vocabulary() const { return vocabulary_; }
  /// The options.
  const VisualPlaceOptions& options() const { return options_; }

 private:
  struct Posting {
    std::uint32_t keyframe = 0;  // Position in ids_.
    float weight = 0.0f;         // The keyframe's weight of the word.
  };

  void Index(std::uint32_t position, const BowVector& v);

  VisualPlaceOptions options_;
  BinaryVocabulary vocabulary_;
  std::vector<std::int64_t> ids_;                                // In the order added.
  std::unordered_map<std::int64_t, std::uint32_t> position_of_;  // id -> position in ids_.
  std::vector<std::vector<BinaryDescriptor>> pending_;           // Until trained: by position.
  std::size_t pending_descriptors_ = 0;
  std::vector<std::vector<Posting>> inverted_;  // Per word, by position (ascending).
  std::size_t postings_ = 0;
};

}  // namespace fieldslam::frontends::loop
