#pragma once
/// MapLocalizer: registration of keyframe scans against a saved map (localization-only mode,
/// estimator.mode: localize; docs/LOCALIZATION.md). The map is the saved keyframes' scans
/// (body frame, Frontend::MapSections "lidar_keyframe_scans") placed with their saved poses in
/// one fixed cloud, held as voxel maps at every stage size; nothing is ever added to it.
///
/// Track: coarse-to-fine ICP (track_voxel_sizes_m) from a predicted pose, then the fit (inlier
/// ratio at fit_radius_m) and the point-to-plane Hessian of the finest stage: the quality
/// figure (the inlier ratio and the sigma of the Hessian's weakest direction).
/// Search: where the prediction is unknown or wrong (the start, a lost track): every guess
/// (a given pose, a GNSS position, or each map keyframe `search_spacing_m` apart) under yaw
/// hypotheses about the world's z axis every yaw_step_deg, each registered through the two
/// coarsest stages on a subsample and scored there; the best `refine_best` are tracked through
/// every stage and the best fit wins.

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "core/config.hpp"
#include "core/map_data.hpp"
#include "core/se3.hpp"
#include "frontends/lidar/registration.hpp"
#include "frontends/lidar/voxel_hash_map.hpp"

namespace fieldslam::frontends::lidar {

/// Options of localization on a saved map (`lidar_frontend.localization:`).
struct MapLocalizerOptions {
  /// Stages of Track, coarse first, m; the map is held at each.
  std::vector<double> track_voxel_sizes_m = {2.0, 1.0, 0.5};
  /// Stages of Search, coarse first, m.
  std::vector<double> search_voxel_sizes_m = {4.0, 2.0, 1.0, 0.5};
  int max_points_per_voxel = 20;        ///< Map capacity per voxel, points.
  int max_iterations = 30;              ///< ICP steps per stage at most.
  double fit_radius_m = 0.3;            ///< Inlier radius of the fit, m.
  double min_inlier_ratio = 0.5;        ///< A fit below this is poor (no map pose handed), 1.
  double point_sigma_m = 0.05;          ///< Noise of one point-to-plane residual, m.
  double information_inflation = 10.0;  ///< Divides the information (correlated residuals).
  double weak_mode_fraction = 0.02;     ///< Modes below this fraction carry no information.
  double yaw_step_deg = 30.0;           ///< Spacing of Search's yaw hypotheses, deg.
  double search_spacing_m = 3.0;        ///< Map keyframes this far apart are global guesses, m.
  int search_source_points = 800;       ///< Subsample Search scores its hypotheses on, points.
  int refine_best = 3;                  ///< Hypotheses Search tracks through every stage.
  int lost_after_poor_fits = 3;         ///< Poor fits in a row before the global search, count.
  /// A track that moved the prediction farther is poor (slid along a featureless axis), m.
  double max_correction_m = 1.5;
  /// The body's pose in the map to start from, [x y z (m) roll pitch yaw (deg)]; empty: a GNSS
  /// fix (with the map's georeference) or the global search over the map's keyframes.
  std::vector<double> initial_pose;
  double initial_search_radius_m = 0.0;  ///< Also guesses this far around a given start, m.

  void Visit(core::ConfigVisitor& v);
};

/// The quality of one registration against the map.
struct MapFit {
  core::SE3 T_world_body;       ///< The registered pose.
  double inlier_ratio = 0.0;    ///< Fraction of the scan within fit_radius_m of the map, 1.
  double rms_residual_m = 0.0;  ///< RMS distance of those inliers, m.
  /// 1-sigma of the weakest direction of the Hessian (translation-like and rotation-like
  /// modes mixed; m for a canal's axis), m; infinity when a mode carries nothing.
  double weakest_sigma = 0.0;
  /// Information of [dt (world, m), dphi (body, rad)], projected onto the well-constrained
  /// modes (core::MapPoseConstraint).
  core::Matrix6d information = core::Matrix6d::Zero();
  int degenerate_modes = 0;  ///< Modes without information.
  int hypotheses = 0;        ///< Poses tried (Search).
  bool good = false;         ///< inlier_ratio >= min_inlier_ratio.
};

/// The fixed map and its registration.
class MapLocalizer {
 public:
  /// Places every keyframe's scan (`scans_body`, aligned with map.keyframes) with its pose.
  MapLocalizer(const core::LocalizationMap& map,
               const std::vector<std::vector<Eigen::Vector3f>>& scans_body,
               const MapLocalizerOptions& options);
  ~MapLocalizer();
  MapLocalizer(const MapLocalizer&) = delete;
  MapLocalizer& operator=(const MapLocalizer&) = delete;

  /// Registers `points_body` (m) from `guess` (T_world_body).
  MapFit Track(const std::vector<Eigen::Vector3d>& points_body, const core::SE3& guess) const;
  /// The best of the yaw hypotheses about each guess; `guesses` empty: the map's keyframes.
  MapFit Search(const std::vector<Eigen::Vector3d>& points_body,
                std::vector<core::SE3> guesses) const;
  /// The map's keyframe nearest to `p_world` (for a GNSS position's orientation guess).
  core::SE3 NearestKeyframe(const Eigen::Vector3d& p_world) const;
  /// Points in the map (its finest stage): the same from load to the end of the run.
  std::size_t NumPoints() const;
  /// Keyframes of the map.
  std::size_t NumKeyframes() const { return keyframes_.size(); }

 private:
  struct Stage;
  MapFit Refine(const std::vector<Eigen::Vector3d>& points_body, const core::SE3& guess,
                const std::vector<const Stage*>& stages) const;
  std::vector<const Stage*> StagesOf(const std::vector<double>& sizes) const;

  MapLocalizerOptions options_;
  std::vector<core::SE3> keyframes_;
  std::vector<std::unique_ptr<Stage>> stages_;  // one per distinct voxel size
};

/// Throws core::Error kConfig naming the key (lidar_frontend.localization.*) for stage lists
/// that are empty, not positive or not coarse first.
void CheckLocalizerOptions(const MapLocalizerOptions& options);

/// The body pose of MapLocalizerOptions::initial_pose; nullopt when it is empty.
std::optional<core::SE3> InitialPoseOf(const MapLocalizerOptions& options);

/// The "lidar_keyframe_scans" section: per keyframe i64 stamp ns, u32 point count, that many
/// 3 float32 (body frame, m).
std::string EncodeKeyframeScans(
    const std::vector<std::pair<core::Timestamp, std::vector<Eigen::Vector3f>>>& scans);
/// Decodes it; throws core::Error kInput naming `map_name` and the section (also for a point
/// that is not finite).
std::vector<std::pair<core::Timestamp, std::vector<Eigen::Vector3f>>> DecodeKeyframeScans(
    const std::string& payload, const std::string& map_name);

}  // namespace fieldslam::frontends::lidar
