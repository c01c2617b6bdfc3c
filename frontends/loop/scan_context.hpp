#pragma once
/// Scan Context (Kim & Kim, "Scan Context: Egocentric Spatial Descriptor for Place Recognition
/// within 3D Point Cloud Map", IROS 2018): a LiDAR place descriptor that recognises a place
/// whatever the heading it is revisited with, so a loop can be found after the estimate has
/// drifted too far for a search around it (frontends/lidar/loop_closure searches within
/// search_radius_m of the estimate; this searches by appearance alone).
///
/// Descriptor (paper sec. III-A): the plane around the keyframe is cut into `num_rings` rings
/// of equal width out to `max_radius_m` and `num_sectors` sectors of equal angle; each bin holds
/// the largest height z + height_offset_m of its points, an empty bin 0. Sector s covers the
/// azimuths [s, s + 1) * 2 pi / num_sectors counter-clockwise from the body x axis.
///
/// Input frame: the caller passes the keyframe's points in a frame centred on the sensor (or
/// body) whose z axis is up, i.e. the body frame with the keyframe's roll and pitch removed
/// (R_level_body = Rz(yaw)^-1 R_world_body from the estimate or the IMU's gravity). A tilted
/// scan moves heights between bins and is not recognised at a level revisit.
///
/// Distance (sec. III-B, eq. 5-6): for each column shift k, the mean over the columns that are
/// non-empty in both of the cosine distance 1 - <q_s, c_{s+k}> / (|q_s| |c_{s+k}|); the
/// distance is the minimum over k, in [0, 1] for non-negative heights (1: nothing in common).
/// The best shift gives the yaw: query column s matches candidate column s + k, so a point at
/// azimuth a in the query is at a + k * 2 pi / num_sectors in the candidate, and
/// `yaw_rad` = k * 2 pi / num_sectors wrapped to (-pi, pi] is the yaw of T_candidate_query
/// (p_candidate = Rz(yaw_rad) p_query): the registration's initial rotation.
///
/// Search (sec. IV): the ring key (each ring's mean, invariant to yaw) of every stored
/// keyframe is indexed in a kd-tree (nanoflann); a query takes the `num_candidates` nearest
/// ring keys, computes the exact distance to each and returns them best first. The sector key
/// (each sector's mean) aligns two descriptors in one pass, so the exact distance needs only
/// the shifts around it (`shift_search_sectors`).
///
/// A match is a hypothesis, not a constraint: it gives a keyframe pair and a yaw for a
/// registration (e.g. RegisterScanPair) and its result should pass a consistency check
/// (frontends/loop/pcm.hpp) before it reaches the graph.

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/config.hpp"
#include "core/time.hpp"

namespace fieldslam::frontends::loop {

/// Options of Scan Context and its database (YAML section chosen by the embedding frontend).
struct ScanContextOptions {
  int num_rings = 20;                 ///< Radial bins (the paper's N_r).
  int num_sectors = 60;               ///< Azimuth bins (N_s), 6 deg each by default.
  double max_radius_m = 80.0;         ///< Points farther (horizontally) are left out, m.
  double height_offset_m = 2.0;       ///< Added to z so bins hold positive heights, m.
  int num_candidates = 10;            ///< Nearest ring keys compared exactly per query.
  double distance_threshold = 0.4;    ///< A match is a loop hypothesis at or below this, 1.
  int shift_search_sectors = 3;       ///< Shifts tried around the sector-key alignment (-1: all).
  int exclude_recent_keyframes = 50;  ///< The most recently added keyframes are never matched.
  double min_age_s = 10.0;            ///< Candidates are at least this much older, s.
  int tree_rebuild_every = 50;        ///< The kd-tree is rebuilt after this many additions.

  void Visit(core::ConfigVisitor& v) {
    v.Field("num_rings", num_rings,
            core::Spec("", "radial bins of the descriptor (equal width out to max_radius_m)")
                .Range(1, 1000));
    v.Field("num_sectors", num_sectors,
            core::Spec("",
                       "azimuth bins of the descriptor; the yaw it recovers is within one "
                       "sector (360 / num_sectors deg)")
                .Range(1, 3600));
    v.Field("max_radius_m", max_radius_m,
            core::Spec("m",
                       "points farther than this horizontally are left out: the sensor's "
                       "useful range in the scene (under a canopy or along a canal a "
                       "smaller radius keeps the rings where the points are)")
                .Min(0.1));
    v.Field("height_offset_m", height_offset_m,
            core::Spec("m",
                       "added to each point's z (levelled frame, origin at the sensor) so "
                       "that bins hold positive heights: about the sensor's height above "
                       "the ground"));
    v.Field("num_candidates", num_candidates,
            core::Spec("",
                       "keyframes with the nearest ring keys (kd-tree) compared exactly per "
                       "query")
                .Range(1, 10000));
    v.Field("distance_threshold", distance_threshold,
            core::Spec("",
                       "a match at or below this distance is a loop hypothesis (cosine "
                       "distance in [0, 1]); high in the reference's 0.2-0.4 because a "
                       "consistency check follows (docs/LOOP.md has the measured separation)")
                .Range(0.0, 1.0));
    v.Field("shift_search_sectors", shift_search_sectors,
            core::Spec("",
                       "the exact distance tries the column shifts within this many sectors "
                       "of the sector-key alignment; -1 tries every shift")
                .Range(-1, 3600));
    v.Field("exclude_recent_keyframes", exclude_recent_keyframes,
            core::Spec("",
                       "the keyframes added last are never candidates (the robot's recent "
                       "path looks like itself)")
                .Range(0, 1000000));
    v.Field(
        "min_age_s", min_age_s,
        core::Spec("s", "candidates are at least this much older than the query's stamp").Min(0.0));
    v.Field("tree_rebuild_every", tree_rebuild_every,
            core::Spec("",
                       "the ring-key kd-tree is rebuilt after this many additions (the "
                       "keyframes added since are searched one by one, so answers do not "
                       "depend on it: only the time does)")
                .Range(1, 1000000));
  }
};

/// Throws kConfig naming the field when the options cannot describe a descriptor.
void ValidateScanContextOptions(const ScanContextOptions& options);

/// The descriptor of one keyframe.
struct ScanContext {
  int num_rings = 0;    ///< Rows.
  int num_sectors = 0;  ///< Columns.
  /// Bin heights, column-major: bins[s * num_rings + r] (ring r, sector s), m; 0 when empty.
  std::vector<float> bins;
  std::vector<float> ring_key;     ///< Mean of each ring over the sectors (yaw invariant), m.
  std::vector<float> sector_key;   ///< Mean of each sector over the rings, m.
  std::vector<float> column_norm;  ///< Euclidean norm of each column, m.
  std::size_t points_used = 0;     ///< Points that fell into a bin.

  /// Height of bin (ring, sector), m.
  float at(int ring, int sector) const {
    return bins[static_cast<std::size_t>(sector) * static_cast<std::size_t>(num_rings) +
                static_cast<std::size_t>(ring)];
  }
};

/// The descriptor of points in a levelled frame (see the file comment), m. Non-finite points
/// and points beyond max_radius_m are skipped. Throws kConfig for invalid options.
ScanContext MakeScanContext(const std::vector<Eigen::Vector3f>& points_level,
                            const ScanContextOptions& options);
/// The same for double-precision points.
ScanContext MakeScanContext(const std::vector<Eigen::Vector3d>& points_level,
                            const ScanContextOptions& options);

/// A descriptor from its bins (column-major, as ScanContext::bins; e.g. one stored earlier),
/// with the keys and norms computed. Throws kInvalidArgument when the sizes do not agree or a
/// bin is not finite.
ScanContext ScanContextFromBins(int num_rings, int num_sectors, std::vector<float> bins);

/// How two descriptors compare.
struct ScanContextMatch {
  double distance = 1.0;     ///< Mean cosine distance at the best shift, in [0, 1] (1: no overlap).
  int shift = 0;             ///< Best column shift k in [0, num_sectors).
  double yaw_rad = 0.0;      ///< Yaw of T_candidate_query, rad, in (-pi, pi].
  int columns_compared = 0;  ///< Columns non-empty in both at the best shift.
};

/// The distance of `query` to `candidate` (see the file comment); `shift_search_sectors` as in
/// ScanContextOptions. Throws kInvalidArgument when the sizes differ.
ScanContextMatch CompareScanContexts(const ScanContext& query, const ScanContext& candidate,
                                     int shift_search_sectors = -1);

/// One candidate place of a query.
struct PlaceCandidate {
  std::int64_t id = -1;            ///< The keyframe id given to Add.
  core::Timestamp stamp_ns = 0;    ///< Its stamp, ns.
  double distance = 1.0;           ///< Scan Context distance, 1.
  double yaw_rad = 0.0;            ///< Yaw of T_candidate_query, rad.
  double ring_key_distance = 0.0;  ///< Euclidean distance of the ring keys, m.
};

/// What a query found.
struct PlaceQuery {
  std::vector<PlaceCandidate> candidates;  ///< Up to num_candidates, best (lowest) first.
  std::optional<PlaceCandidate> match;     ///< The best one when at or below the threshold.
  std::size_t eligible = 0;                ///< Stored keyframes old enough to be candidates.
};

/// The keyframes' descriptors and the place search (see the file comment). Deterministic: the
/// same Adds and queries give the same answers (ties go to the earlier keyframe).
class ScanContextDatabase {
 public:
  /// Throws kConfig for invalid options.
  explicit ScanContextDatabase(const ScanContextOptions& options = {});
  ~ScanContextDatabase();
  ScanContextDatabase(ScanContextDatabase&&) noexcept;
  ScanContextDatabase& operator=(ScanContextDatabase&&) noexcept;

  /// Stores a keyframe's descriptor. Stamps must not decrease (kInvalidArgument), the
  /// descriptor must have the options' size (kInvalidArgument).
  void Add(std::int64_t id, core::Timestamp stamp_ns, ScanContext descriptor);
  /// The stored keyframes most like `descriptor`, among those older than min_age_s before
  /// `now_ns` and not among the exclude_recent_keyframes added last.
  PlaceQuery Query(const ScanContext& descriptor, core::Timestamp now_ns) const;

  /// Stored keyframes.
  std::size_t size() const { return ids_.size(); }
  /// The stored descriptor of the i-th keyframe added.
  const ScanContext& descriptor(std::size_t i) const { return descriptors_[i]; }
  /// The options in use.
  const ScanContextOptions& options() const { return options_; }

 private:
  struct Tree;
  void Rebuild();

  ScanContextOptions options_;
  std::vector<std::int64_t> ids_;
  std::vector<core::Timestamp> stamps_;
  std::vector<ScanContext> descriptors_;
  std::vector<float> ring_keys_;  // size() * num_rings, row per keyframe
  std::unique_ptr<Tree> tree_;    // over the first tree_size_ keyframes
  std::size_t tree_size_ = 0;
};

}  // namespace fieldslam::frontends::loop
