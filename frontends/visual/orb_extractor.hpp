#pragma once
/// ORB features spread over the image (the grid bucketing of ORB-SLAM2's ORBextractor, without
/// its quadtree): FAST corners on every pyramid level (fast_threshold, retried at
/// min_fast_threshold in cells that found none), an equal share of the budget for every
/// cell_size_px cell taken by FAST score, the rest of the budget to the strongest remaining
/// corners; orientation by intensity centroid (Rublee et al. 2011) and the rBRIEF descriptors of
/// cv::ORB, computed level by level on the same pyramid images (a one-level cv::ORB, so the
/// pyramid is built once). cv::ORB's own detector keeps the globally strongest corners, which
/// cluster on foliage and leave roads and walls empty.

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <vector>

#include "frontends/visual/visual_options.hpp"

namespace fieldslam::frontends::visual {

/// A 256-bit ORB descriptor.
using Descriptor = std::array<std::uint64_t, 4>;

/// Hamming distance between two descriptors, bits.
inline int Hamming(const Descriptor& a, const Descriptor& b) {
  return __builtin_popcountll(a[0] ^ b[0]) + __builtin_popcountll(a[1] ^ b[1]) +
         __builtin_popcountll(a[2] ^ b[2]) + __builtin_popcountll(a[3] ^ b[3]);
}

/// Keypoints of one image with their descriptors and a grid for radius searches.
struct ImageFeatures {
  std::vector<cv::KeyPoint> keypoints;  ///< Level-0 pixel positions, octave, response.
  std::vector<Descriptor> descriptors;  ///< One per keypoint.
  int width = 0;                        ///< Image width, pixels.
  int height = 0;                       ///< Image height, pixels.
  int grid_cell_px = 16;                ///< Side of a search-grid cell, pixels.
  int grid_cols = 0;                    ///< Search-grid columns.
  int grid_rows = 0;                    ///< Search-grid rows.
  std::vector<std::vector<int>> grid;   ///< Keypoint indices per cell, row-major.

  std::size_t size() const { return keypoints.size(); }
  /// Indices of keypoints within `radius` pixels of (u, v).
  void Near(double u, double v, double radius, std::vector<int>* out) const;
};

/// Extracts bucketed ORB features. Holds the cv::ORB instance (reused across frames).
class OrbExtractor {
 public:
  /// An extractor with `options`.
  explicit OrbExtractor(const FeatureOptions& options);
  /// Features of a CV_8UC1 image.
  ImageFeatures Extract(const cv::Mat& image) const;
  /// Scale of a pyramid level relative to level 0.
  double LevelScale(int octave) const;

 private:
  FeatureOptions options_;
  cv::Ptr<cv::ORB> orb_;  // One level: describes keypoints of one pyramid image.
  std::vector<double> level_scale_;
  std::vector<int> umax_;  // Half-widths of the circular orientation patch per row.
};

}  // namespace fieldslam::frontends::visual
