#include "frontends/loop/scan_context.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nanoflann.hpp>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace fieldslam::frontends::loop {

namespace {

[[noreturn]] void ThrowConfig(const std::string& key, const std::string& message) {
  core::ErrorLocation loc;
  loc.key = key;
  throw core::Error(core::ErrorKind::kConfig, loc, message);
}

// Ring key, sector key and column norms of the bins.
void ComputeKeys(ScanContext& sc) {
  const std::size_t rings = static_cast<std::size_t>(sc.num_rings);
  const std::size_t sectors = static_cast<std::size_t>(sc.num_sectors);
  sc.ring_key.assign(rings, 0.0f);
  sc.sector_key.assign(sectors, 0.0f);
  sc.column_norm.assign(sectors, 0.0f);
  for (std::size_t s = 0; s < sectors; ++s) {
    double sum = 0.0, sum2 = 0.0;
    for (std::size_t r = 0; r < rings; ++r) {
      const double b = sc.bins[s * rings + r];
      sum += b;
      sum2 += b * b;
    }
    sc.sector_key[s] = static_cast<float>(sum / static_cast<double>(rings));
    sc.column_norm[s] = static_cast<float>(std::sqrt(sum2));
  }
  for (std::size_t r = 0; r < rings; ++r) {
    double sum = 0.0;
    for (std::size_t s = 0; s < sectors; ++s) sum += sc.bins[s * rings + r];
    sc.ring_key[r] = static_cast<float>(sum / static_cast<double>(sectors));
  }
}

template <class Point>
ScanContext Make(const std::vector<Point>& points, const ScanContextOptions& o) {
  ValidateScanContextOptions(o);
  ScanContext sc;
  sc.num_rings = o.num_rings;
  sc.num_sectors = o.num_sectors;
  const std::size_t rings = static_cast<std::size_t>(o.num_rings);
  const std::size_t sectors = static_cast<std::size_t>(o.num_sectors);
  // Empty bins start below any height so that a bin's first point sets it; they become 0 below.
  constexpr float kEmpty = -std::numeric_limits<float>::infinity();
  sc.bins.assign(rings * sectors, kEmpty);
  const double ring_width = o.max_radius_m / o.num_rings;
  const double sector_angle = 2.0 * M_PI / o.num_sectors;
  const double max_r2 = o.max_radius_m * o.max_radius_m;
  for (const auto& p : points) {
    const double x = static_cast<double>(p.x()), y = static_cast<double>(p.y()),
                 z = static_cast<double>(p.z());
    if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) continue;
    const double r2 = x * x + y * y;
    if (r2 >= max_r2) continue;
    double azimuth = std::atan2(y, x);
    if (azimuth < 0.0) azimuth += 2.0 * M_PI;
    const std::size_t ring =
        std::min(rings - 1, static_cast<std::size_t>(std::sqrt(r2) / ring_width));
    const std::size_t sector =
        std::min(sectors - 1, static_cast<std::size_t>(azimuth / sector_angle));
    float& bin = sc.bins[sector * rings + ring];
    bin = std::max(bin, static_cast<float>(z + o.height_offset_m));
    ++sc.points_used;
  }
  for (float& b : sc.bins) {
    if (b == kEmpty) b = 0.0f;
  }
  ComputeKeys(sc);
  return sc;
}

// Mean cosine distance of query column s to candidate column s + shift over the columns
// non-empty in both (eq. 5); 1 and no columns when none is.
std::pair<double, int> ShiftedDistance(const ScanContext& q, const ScanContext& c, int shift) {
  const int n = q.num_sectors;
  const std::size_t rings = static_cast<std::size_t>(q.num_rings);
  double sum = 0.0;
  int used = 0;
  for (int s = 0, t = shift % n; s < n; ++s, t = t + 1 == n ? 0 : t + 1) {
    const float nq = q.column_norm[static_cast<std::size_t>(s)];
    const float nc = c.column_norm[static_cast<std::size_t>(t)];
    if (nq <= 0.0f || nc <= 0.0f) continue;
    const float* a = &q.bins[static_cast<std::size_t>(s) * rings];
    const float* b = &c.bins[static_cast<std::size_t>(t) * rings];
    double dot = 0.0;
    for (std::size_t r = 0; r < rings; ++r) dot += static_cast<double>(a[r]) * b[r];
    sum += 1.0 - dot / (static_cast<double>(nq) * static_cast<double>(nc));
    ++used;
  }
  if (used == 0) return {1.0, 0};
  return {sum / used, used};
}

// The shift k minimising |sector_key_q[s] - sector_key_c[s + k]|^2 (the paper's one-pass
// alignment); the lowest k on ties.
int AlignSectorKeys(const ScanContext& q, const ScanContext& c) {
  const std::size_t n = static_cast<std::size_t>(q.num_sectors);
  // The candidate's key twice in a row, so that a shift is a plain offset.
  std::vector<float> twice(2 * n);
  std::copy(c.sector_key.begin(), c.sector_key.end(), twice.begin());
  std::copy(c.sector_key.begin(), c.sector_key.end(), twice.begin() + static_cast<long>(n));
  int best = 0;
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < n; ++k) {
    double cost = 0.0;
    for (std::size_t s = 0; s < n; ++s) {
      const double d = static_cast<double>(q.sector_key[s]) - twice[s + k];
      cost += d * d;
    }
    if (cost < best_cost) {
      best_cost = cost;
      best = static_cast<int>(k);
    }
  }
  return best;
}

bool SameShape(const ScanContext& a, int rings, int sectors) {
  const std::size_t r = static_cast<std::size_t>(rings), s = static_cast<std::size_t>(sectors);
  return a.num_rings == rings && a.num_sectors == sectors && a.bins.size() == r * s &&
         a.ring_key.size() == r && a.sector_key.size() == s && a.column_norm.size() == s;
}

// The nanoflann dataset: ring keys, one row of `dim` floats per keyframe.
struct RingKeyRows {
  std::vector<float> keys;
  std::size_t dim = 0;
  std::size_t kdtree_get_point_count() const { return dim == 0 ? 0 : keys.size() / dim; }
  float kdtree_get_pt(std::size_t idx, std::size_t d) const { return keys[idx * dim + d]; }
  template <class BBox>
  bool kdtree_get_bbox(BBox& /*bb*/) const {
    return false;
  }
};

using RingKeyTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, RingKeyRows>,
                                        RingKeyRows, -1, std::uint32_t>;

// The k nearest keys among the indices below `limit`, ordered by (squared distance, index):
// what a plain KNNResultSet gives, less the keyframes too recent to be candidates.
class NearestBelow {
 public:
  using DistanceType = float;
  using IndexType = std::uint32_t;
  NearestBelow(std::size_t k, std::size_t limit) : k_(k), limit_(limit) {}
  bool addPoint(float dist, std::uint32_t index) {
    if (index >= limit_) return true;
    Insert(best_, k_, dist, index);
    return true;
  }
  float worstDist() const {
    return best_.size() < k_ ? std::numeric_limits<float>::max() : best_.back().first;
  }
  bool full() const { return best_.size() >= k_; }
  const std::vector<std::pair<float, std::uint32_t>>& best() const { return best_; }

  static void Insert(std::vector<std::pair<float, std::uint32_t>>& best, std::size_t k, float dist,
                     std::uint32_t index) {
    const std::pair<float, std::uint32_t> item(dist, index);
    if (best.size() >= k && !(item < best.back())) return;
    best.insert(std::upper_bound(best.begin(), best.end(), item), item);
    if (best.size() > k) best.pop_back();
  }

 private:
  std::size_t k_;
  std::size_t limit_;
  std::vector<std::pair<float, std::uint32_t>> best_;
};

}  // namespace

void ValidateScanContextOptions(const ScanContextOptions& o) {
  if (o.num_rings < 1) ThrowConfig("num_rings", "must be at least 1");
  if (o.num_sectors < 1) ThrowConfig("num_sectors", "must be at least 1");
  if (!(o.max_radius_m > 0.0) || !std::isfinite(o.max_radius_m)) {
    ThrowConfig("max_radius_m", "must be a positive finite radius");
  }
  if (!std::isfinite(o.height_offset_m)) ThrowConfig("height_offset_m", "must be finite");
  if (o.num_candidates < 1) ThrowConfig("num_candidates", "must be at least 1");
  if (!(o.distance_threshold >= 0.0 && o.distance_threshold <= 1.0)) {
    ThrowConfig("distance_threshold", "must be in [0, 1]");
  }
  if (o.shift_search_sectors < -1) ThrowConfig("shift_search_sectors", "must be -1 or more");
  if (o.exclude_recent_keyframes < 0) ThrowConfig("exclude_recent_keyframes", "must be >= 0");
  if (!(o.min_age_s >= 0.0)) ThrowConfig("min_age_s", "must be >= 0");
  if (o.tree_rebuild_every < 1) ThrowConfig("tree_rebuild_every", "must be at least 1");
}

ScanContext MakeScanContext(const std::vector<Eigen::Vector3f>& points_level,
                            const ScanContextOptions& options) {
  return Make(points_level, options);
}

ScanContext MakeScanContext(const std::vector<Eigen::Vector3d>& points_level,
                            const ScanContextOptions& options) {
  return Make(points_level, options);
}

ScanContext ScanContextFromBins(int num_rings, int num_sectors, std::vector<float> bins) {
  if (num_rings < 1 || num_sectors < 1 ||
      bins.size() != static_cast<std::size_t>(num_rings) * static_cast<std::size_t>(num_sectors)) {
    core::ThrowInvalidArgument("ScanContextFromBins: " + std::to_string(bins.size()) +
                               " bins for " + std::to_string(num_rings) + "x" +
                               std::to_string(num_sectors));
  }
  for (float b : bins) {
    if (!std::isfinite(b)) core::ThrowInvalidArgument("ScanContextFromBins: a bin is not finite");
  }
  ScanContext sc;
  sc.num_rings = num_rings;
  sc.num_sectors = num_sectors;
  sc.bins = std::move(bins);
  ComputeKeys(sc);
  return sc;
}

ScanContextMatch CompareScanContexts(const ScanContext& query, const ScanContext& candidate,
                                     int shift_search_sectors) {
  if (!SameShape(query, candidate.num_rings, candidate.num_sectors) ||
      !SameShape(candidate, query.num_rings, query.num_sectors) || query.num_sectors < 1) {
    core::ThrowInvalidArgument(
        "CompareScanContexts: descriptors of different sizes (" + std::to_string(query.num_rings) +
        "x" + std::to_string(query.num_sectors) + " and " + std::to_string(candidate.num_rings) +
        "x" + std::to_string(candidate.num_sectors) + ")");
  }
  const int n = query.num_sectors;
  // The shifts to try: all, or a window around the sector-key alignment, each once.
  int first = 0, count = n;
  if (shift_search_sectors >= 0 && 2 * shift_search_sectors + 1 < n) {
    first = AlignSectorKeys(query, candidate) - shift_search_sectors + n;
    count = 2 * shift_search_sectors + 1;
  }
  ScanContextMatch best;
  best.distance = std::numeric_limits<double>::infinity();
  for (int i = 0; i < count; ++i) {
    const int k = (first + i) % n;
    const auto [d, used] = ShiftedDistance(query, candidate, k);
    // Ties go to the smaller shift, whatever order the window visits them in.
    if (d < best.distance || (d == best.distance && k < best.shift)) {
      best.distance = d;
      best.shift = k;
      best.columns_compared = used;
    }
  }
  const double sector_angle = 2.0 * M_PI / n;
  best.yaw_rad = (best.shift <= n / 2 ? best.shift : best.shift - n) * sector_angle;
  if (best.yaw_rad <= -M_PI) best.yaw_rad += 2.0 * M_PI;
  return best;
}

struct ScanContextDatabase::Tree {
  RingKeyRows rows;
  std::unique_ptr<RingKeyTree> index;
};

ScanContextDatabase::ScanContextDatabase(const ScanContextOptions& options) : options_(options) {
  ValidateScanContextOptions(options_);
}

ScanContextDatabase::~ScanContextDatabase() = default;
ScanContextDatabase::ScanContextDatabase(ScanContextDatabase&&) noexcept = default;
ScanContextDatabase& ScanContextDatabase::operator=(ScanContextDatabase&&) noexcept = default;

void ScanContextDatabase::Add(std::int64_t id, core::Timestamp stamp_ns, ScanContext descriptor) {
  if (!SameShape(descriptor, options_.num_rings, options_.num_sectors)) {
    core::ThrowInvalidArgument("ScanContextDatabase::Add: descriptor of keyframe " +
                               std::to_string(id) + " is " + std::to_string(descriptor.num_rings) +
                               "x" + std::to_string(descriptor.num_sectors) + ", expected " +
                               std::to_string(options_.num_rings) + "x" +
                               std::to_string(options_.num_sectors));
  }
  if (!stamps_.empty() && stamp_ns < stamps_.back()) {
    core::ThrowInvalidArgument("ScanContextDatabase::Add: stamp of keyframe " + std::to_string(id) +
                               " (" + core::FormatSeconds(stamp_ns) +
                               " s) is before the last one (" +
                               core::FormatSeconds(stamps_.back()) + " s)");
  }
  if (ids_.size() >= std::numeric_limits<std::uint32_t>::max()) {
    core::ThrowInvalidArgument("ScanContextDatabase::Add: too many keyframes");
  }
  ids_.push_back(id);
  stamps_.push_back(stamp_ns);
  ring_keys_.insert(ring_keys_.end(), descriptor.ring_key.begin(), descriptor.ring_key.end());
  descriptors_.push_back(std::move(descriptor));
  if (ids_.size() - tree_size_ >= static_cast<std::size_t>(options_.tree_rebuild_every)) {
    Rebuild();
  }
}

void ScanContextDatabase::Rebuild() {
  auto tree = std::make_unique<Tree>();
  tree->rows.dim = static_cast<std::size_t>(options_.num_rings);
  tree->rows.keys = ring_keys_;
  tree->index = std::make_unique<RingKeyTree>(tree->rows.dim, tree->rows,
                                              nanoflann::KDTreeSingleIndexAdaptorParams(10));
  tree_ = std::move(tree);
  tree_size_ = ids_.size();
}

PlaceQuery ScanContextDatabase::Query(const ScanContext& descriptor, core::Timestamp now_ns) const {
  if (!SameShape(descriptor, options_.num_rings, options_.num_sectors)) {
    core::ThrowInvalidArgument(
        "ScanContextDatabase::Query: descriptor is " + std::to_string(descriptor.num_rings) + "x" +
        std::to_string(descriptor.num_sectors) + ", expected " +
        std::to_string(options_.num_rings) + "x" + std::to_string(options_.num_sectors));
  }
  PlaceQuery out;
  // Stamps do not decrease, so the eligible keyframes are a prefix [0, limit).
  const std::size_t recent = static_cast<std::size_t>(options_.exclude_recent_keyframes);
  std::size_t limit = ids_.size() > recent ? ids_.size() - recent : 0;
  // now - min_age, saturated (a huge min_age leaves nothing eligible).
  constexpr core::Timestamp kLowest = std::numeric_limits<core::Timestamp>::min();
  const core::Timestamp age_ns = core::FromSeconds(options_.min_age_s);
  const core::Timestamp newest =
      !core::IsValidStamp(age_ns) || now_ns < kLowest + age_ns ? kLowest : now_ns - age_ns;
  limit = std::min<std::size_t>(
      limit, static_cast<std::size_t>(std::upper_bound(stamps_.begin(), stamps_.end(), newest) -
                                      stamps_.begin()));
  out.eligible = limit;
  if (limit == 0) return out;

  const std::size_t k = static_cast<std::size_t>(options_.num_candidates);
  const std::size_t dim = static_cast<std::size_t>(options_.num_rings);
  NearestBelow nearest(k, limit);
  if (tree_ && tree_size_ > 0) {
    tree_->index->findNeighbors(nearest, descriptor.ring_key.data(), nanoflann::SearchParams());
  }
  // The keyframes added since the last rebuild, one by one.
  std::vector<std::pair<float, std::uint32_t>> best = nearest.best();
  for (std::size_t i = tree_size_; i < limit; ++i) {
    float d2 = 0.0f;
    for (std::size_t r = 0; r < dim; ++r) {
      const float d = descriptor.ring_key[r] - ring_keys_[i * dim + r];
      d2 += d * d;
    }
    NearestBelow::Insert(best, k, d2, static_cast<std::uint32_t>(i));
  }

  std::vector<std::pair<PlaceCandidate, std::uint32_t>> found;
  for (const auto& [d2, index] : best) {
    const ScanContextMatch m =
        CompareScanContexts(descriptor, descriptors_[index], options_.shift_search_sectors);
    PlaceCandidate c;
    c.id = ids_[index];
    c.stamp_ns = stamps_[index];
    c.distance = m.distance;
    c.yaw_rad = m.yaw_rad;
    c.ring_key_distance = std::sqrt(static_cast<double>(d2));
    found.emplace_back(c, index);
  }
  // Best first; ties go to the earlier keyframe.
  std::sort(found.begin(), found.end(), [](const auto& a, const auto& b) {
    return a.first.distance < b.first.distance ||
           (a.first.distance == b.first.distance && a.second < b.second);
  });
  for (const auto& f : found) out.candidates.push_back(f.first);
  if (!out.candidates.empty() && out.candidates.front().distance <= options_.distance_threshold) {
    out.match = out.candidates.front();
  }
  return out;
}

}  // namespace fieldslam::frontends::loop
