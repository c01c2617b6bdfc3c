#include "frontends/loop/visual_place_database.hpp"

#include <algorithm>
#include <cstddef>
#include <string>

#include "core/error.hpp"

namespace fieldslam::frontends::loop {

namespace {

void CheckOptions(const VisualPlaceOptions& o) {
  auto fail = [](const std::string& what) {
    core::ThrowInvalidArgument("VisualPlaceDatabase: " + what);
  };
  if (o.train_after_keyframes < 1) fail("train_after_keyframes below 1");
  if (o.min_training_descriptors < 1) fail("min_training_descriptors below 1");
  if (o.min_age_keyframes < 0) fail("min_age_keyframes below 0");
  if (!(o.min_score >= 0.0 && o.min_score <= 1.0)) fail("min_score not in [0, 1]");
  if (!(o.min_normalized_score >= 0.0)) fail("min_normalized_score below 0");
  if (!(o.min_prior_score >= 0.0 && o.min_prior_score <= 1.0)) {
    fail("min_prior_score not in [0, 1]");
  }
  if (!(o.min_fraction_of_best >= 0.0 && o.min_fraction_of_best <= 1.0)) {
    fail("min_fraction_of_best not in [0, 1]");
  }
  if (o.max_candidates < 1) fail("max_candidates below 1");
}

}  // namespace

const char* ToString(VisualPlaceStatus status) {
  switch (status) {
    case VisualPlaceStatus::kOk:
      return "ok";
    case VisualPlaceStatus::kNotTrained:
      return "not trained";
    case VisualPlaceStatus::kNoWords:
      return "no words";
    case VisualPlaceStatus::kNoPrevious:
      return "no previous keyframe";
    case VisualPlaceStatus::kLowPriorScore:
      return "low prior score";
  }
  return "unknown";
}

VisualPlaceDatabase::VisualPlaceDatabase(const VisualPlaceOptions& options)
    : options_(options), vocabulary_(options.vocabulary) {
  CheckOptions(options_);
}

VisualPlaceAddResult VisualPlaceDatabase::Add(std::int64_t keyframe_id,
                                              const std::vector<BinaryDescriptor>& descriptors) {
  if (position_of_.count(keyframe_id) != 0) {
    core::ThrowInvalidArgument("VisualPlaceDatabase::Add: keyframe " + std::to_string(keyframe_id) +
                               " was added before");
  }
  const auto position = static_cast<std::uint32_t>(ids_.size());
  ids_.push_back(keyframe_id);
  position_of_.emplace(keyframe_id, position);

  VisualPlaceAddResult result;
  if (trained()) {
    const BowVector v = vocabulary_.Transform(descriptors);
    Index(position, v);
    result.indexed = true;
    result.words = v.size();
    return result;
  }
  pending_.push_back(descriptors);
  pending_descriptors_ += descriptors.size();
  // Waiting is bounded: while it goes on, the pending keyframes hold fewer than
  // min_training_descriptors descriptors in all.
  if (pending_.size() < static_cast<std::size_t>(options_.train_after_keyframes) ||
      pending_descriptors_ < static_cast<std::size_t>(options_.min_training_descriptors)) {
    return result;
  }
  result.training = vocabulary_.Train(pending_);
  result.trained_now = true;
  inverted_.assign(vocabulary_.size(), {});
  // pending_ holds every keyframe added so far, by position.
  for (std::size_t p = 0; p < pending_.size(); ++p) {
    const BowVector v = vocabulary_.Transform(pending_[p]);
    Index(static_cast<std::uint32_t>(p), v);
    if (p == position) result.words = v.size();
  }
  pending_.clear();
  pending_.shrink_to_fit();
  pending_descriptors_ = 0;
  result.indexed = true;
  return result;
}

void VisualPlaceDatabase::Index(std::uint32_t position, const BowVector& v) {
  for (const BowEntry& e : v) {
    inverted_[e.word].push_back(Posting{position, static_cast<float>(e.weight)});
  }
  postings_ += v.size();
}

VisualPlaceQuery VisualPlaceDatabase::Query(const std::vector<BinaryDescriptor>& descriptors,
                                            std::int64_t keyframe_id) const {
  VisualPlaceQuery result;
  if (!trained()) return result;  // kNotTrained
  const BowVector q = vocabulary_.Transform(descriptors);
  result.words = q.size();
  if (q.empty()) {
    result.status = VisualPlaceStatus::kNoWords;
    return result;
  }
  const auto found = position_of_.find(keyframe_id);
  const std::size_t self = found != position_of_.end() ? found->second : ids_.size();
  if (self == 0) {
    result.status = VisualPlaceStatus::kNoPrevious;
    return result;
  }
  const std::size_t previous = self - 1;
  const auto min_age = static_cast<std::size_t>(options_.min_age_keyframes);
  // Candidates are at positions <= self - min_age; the prior is at self - 1. Keyframes added
  // after the query keyframe are never scored.
  const std::size_t last = std::max(previous, self >= min_age ? self - min_age : 0);
  const bool any_candidate = self >= min_age;

  // score(q, v) = sum over shared words of min(q_i, v_i) (L1Score), accumulated per keyframe.
  std::vector<double> score(last + 1, 0.0);
  std::vector<std::uint32_t> touched;
  for (const BowEntry& e : q) {
    for (const Posting& p : inverted_[e.word]) {
      if (p.keyframe > last) break;  // Postings are by position.
      if (score[p.keyframe] == 0.0) touched.push_back(p.keyframe);
      score[p.keyframe] += std::min(e.weight, static_cast<double>(p.weight));
    }
  }
  result.prior_score = std::min(score[previous], 1.0);
  if (result.prior_score < options_.min_prior_score || result.prior_score <= 0.0) {
    result.status = VisualPlaceStatus::kLowPriorScore;
    return result;
  }
  result.status = VisualPlaceStatus::kOk;
  if (!any_candidate) return result;
  const std::size_t newest_candidate = self - min_age;
  std::vector<std::uint32_t> kept;
  for (const std::uint32_t k : touched) {
    if (k > newest_candidate) continue;
    ++result.scored_keyframes;
    const double s = std::min(score[k], 1.0);
    if (s < options_.min_score || s / result.prior_score < options_.min_normalized_score) continue;
    kept.push_back(k);
  }
  // Best score first, ties to the older keyframe (the position order is the order added).
  const auto better = [&score](std::uint32_t a, std::uint32_t b) {
    return score[a] != score[b] ? score[a] > score[b] : a < b;
  };
  const std::size_t n = std::min(kept.size(), static_cast<std::size_t>(options_.max_candidates));
  std::partial_sort(kept.begin(), kept.begin() + static_cast<std::ptrdiff_t>(n), kept.end(),
                    better);
  for (std::size_t i = 0; i < n; ++i) {
    const double s = std::min(score[kept[i]], 1.0);
    if (s < options_.min_fraction_of_best * std::min(score[kept[0]], 1.0)) break;
    result.candidates.push_back(VisualPlaceCandidate{ids_[kept[i]], s, s / result.prior_score});
  }
  return result;
}

}  // namespace fieldslam::frontends::loop
