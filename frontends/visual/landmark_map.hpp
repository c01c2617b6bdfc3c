#pragma once
/// The local map of the visual frontend: landmarks anchored in keyframes, each a point in the
/// (rectified) world with a position covariance, fused over the keyframes that see it in
/// stereo, and culled when it stops being found. SearchByProjection matches landmarks to the
/// features of a new frame around their projection at a predicted pose.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "core/se3.hpp"
#include "frontends/visual/orb_extractor.hpp"
#include "frontends/visual/stereo_rectifier.hpp"
#include "frontends/visual/visual_options.hpp"

namespace fieldslam::frontends::visual {

/// One landmark of the local map.
struct Landmark {
  std::int64_t id = -1;                                      ///< Unique id.
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();         ///< Position, m (rectified world).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< Of p_world, m^2.
  Descriptor descriptor{};                                   ///< Descriptor of the last match.
  int octave = 0;                                            ///< Pyramid level of the last match.
  std::int64_t anchor_keyframe_id = -1;                      ///< Keyframe that created it.
  Eigen::Quaterniond q_world_anchor = Eigen::Quaterniond::Identity();  ///< Anchor rotation.
  Eigen::Vector2d anchor_bearing = Eigen::Vector2d::Zero();  ///< (x/z, y/z) in the anchor.
  double anchor_inverse_depth = 0.0;                         ///< 1/z in the anchor, 1/m.
  std::int64_t created_frame = 0;                            ///< Frame number of creation.
  std::int64_t last_seen_frame = 0;                          ///< Frame number of the last match.
  int visible_count = 0;                                     ///< Frames predicting it in view.
  int found_count = 0;                                       ///< Frames matching it.
};

/// A landmark-to-feature match of the projection search.
struct MapMatch {
  int landmark = -1;  ///< Index into LandmarkMap::landmarks().
  int feature = -1;   ///< Index of the left keypoint.
  int distance = 0;   ///< Hamming distance, bits.
};

/// Covariance (m^2) of the rectified-camera point of (u, v, disparity d) for pixel noise sigma
/// (px) on u, v and d: J diag(s^2, s^2, s^2) J^T with J = d(x, y, z)/d(u, v, d).
Eigen::Matrix3d TriangulationCovariance(const RectifiedCamera& camera,
                                        const Eigen::Vector3d& p_camera, double disparity,
                                        double sigma_px);

/// Landmarks of the local map.
class LandmarkMap {
 public:
  /// An empty map with `options`.
  explicit LandmarkMap(const MapOptions& options) : options_(options) {}
  /// Adds a landmark, assigning its id; returns the id.
  std::int64_t Add(Landmark landmark);
  /// Fuses a new stereo estimate (world, m; covariance m^2) into landmark `index` when it is
  /// consistent (Mahalanobis^2 below 11.34, chi2 99 % of 3 dof); returns whether it was fused.
  bool Fuse(std::size_t index, const Eigen::Vector3d& p_world, const Eigen::Matrix3d& covariance);
  /// Removes landmarks unseen for longer than max_unseen_frames, found too rarely, or beyond
  /// max_landmarks (oldest first); landmarks created at `frame` stay.
  void Cull(std::int64_t frame);
  /// Removes every landmark.
  void Clear() { landmarks_.clear(); }
  /// The landmarks.
  std::vector<Landmark>& landmarks() { return landmarks_; }
  /// The landmarks.
  const std::vector<Landmark>& landmarks() const { return landmarks_; }
  /// Number of landmarks.
  std::size_t size() const { return landmarks_.size(); }

 private:
  MapOptions options_;
  std::vector<Landmark> landmarks_;
  std::int64_t next_id_ = 0;
};

/// Result of the projection search.
struct ProjectionSearch {
  std::vector<MapMatch> matches;  ///< At most one per feature and per landmark.
  std::vector<int> visible;       ///< Indices of landmarks projected inside the image.
};

/// Matches landmarks to left features around their projections at T_camera_world (rectified):
/// candidates within radius_px * level scale of the projection and within one pyramid level;
/// the best is kept when below max_hamming and below ratio * the second best; a feature claimed
/// by several landmarks keeps the closest descriptor.
ProjectionSearch SearchByProjection(const LandmarkMap& map, const core::SE3& T_camera_world,
                                    const RectifiedCamera& camera, const ImageFeatures& features,
                                    const OrbExtractor& extractor, double radius_px,
                                    const TrackingOptions& options);

}  // namespace fieldslam::frontends::visual
