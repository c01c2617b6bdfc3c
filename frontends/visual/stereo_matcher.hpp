#pragma once
/// Left-right matching of ORB features on a rectified pair, and triangulation.
///
/// For every left keypoint, the right keypoints whose row lies within row_band_px * s (s the
/// scale of the keypoint's pyramid level) and whose column gives a disparity inside the depth
/// range are compared by Hamming distance; the best is kept when it is below max_hamming and
/// below ratio * the second best, and when no other left keypoint claims the same right one with
/// a smaller distance. The disparity is then refined to subpixel precision by a SAD search of a
/// (2w+1)^2 mean-removed patch along the row and a parabola through the three costs around the
/// minimum (as ORB-SLAM2's Frame::ComputeStereoMatches); a minimum at the search border or a SAD
/// cost beyond 2.1 x the median is rejected. Triangulation: z = fx b / d, x = (u - cx) z / fx,
/// y = (v - cy) z / fy in the rectified left camera.

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <vector>

#include "frontends/visual/orb_extractor.hpp"
#include "frontends/visual/stereo_rectifier.hpp"
#include "frontends/visual/visual_options.hpp"

namespace fieldslam::frontends::visual {

/// Stereo information per left keypoint (index = left keypoint index).
struct StereoMatches {
  std::vector<double> u_right;          ///< Right column, pixels; NaN when unmatched.
  std::vector<Eigen::Vector3d> points;  ///< Rectified left-camera point, m (unmatched: 0).
  int count = 0;                        ///< Matched keypoints.

  /// True when left keypoint i has a stereo match.
  bool Has(std::size_t i) const { return !std::isnan(u_right[i]); }
};

/// Matches left and right features of a rectified pair.
class StereoMatcher {
 public:
  /// A matcher for `camera` with `options`; `extractor` gives the pyramid scales.
  StereoMatcher(const StereoMatchOptions& options, const RectifiedCamera& camera,
                const OrbExtractor& extractor);
  /// Stereo matches of `left` in `right`; `left_image`, `right_image` are the rectified images
  /// the features came from (for the subpixel refinement).
  StereoMatches Match(const ImageFeatures& left, const ImageFeatures& right,
                      const cv::Mat& left_image, const cv::Mat& right_image) const;

 private:
  StereoMatchOptions options_;
  RectifiedCamera camera_;
  const OrbExtractor& extractor_;
};

/// Point in the rectified left camera of (u, v) with disparity d, m.
inline Eigen::Vector3d Triangulate(const RectifiedCamera& c, double u, double v, double d) {
  const double z = c.fx * c.baseline_m / d;
  return {(u - c.cx) * z / c.fx, (v - c.cy) * z / c.fy, z};
}

}  // namespace fieldslam::frontends::visual
