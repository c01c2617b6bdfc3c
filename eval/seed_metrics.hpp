#pragma once
/// The figures the seed papers report besides APE/RPE:
///  - RMSE per axis (x, y, z, m) of the aligned position errors and their mean;
///  - APE stratified by the reference's self-reported accuracy (e.g. GNSS horizontal accuracy
///    below 10 m, below 1 m, all): the APE statistics over the poses whose reference accuracy
///    is below each threshold;
///  - the irrigation paper's segmentation accuracy score for a width or height series:
///    S = 1/N sum_t (100 - |GT_t - RT_t| / GT_t * 100) (%), GT the measured ground truth,
///    RT the value recovered by the method;
///  - RMSE and Pearson correlation between two elevation rasters (DSM vs DSM) sampled along
///    given profiles (bilinear interpolation, cells without data skipped).
/// Undefined results are errors, never NaN: a zero ground truth in the score, fewer than two
/// valid profile samples, a constant profile for Pearson (reported as not available).

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "eval/metrics.hpp"

namespace fieldslam::eval {

/// RMSE of the position error along each axis, m.
struct AxisRmse {
  double x = 0.0;     ///< RMSE of est.x - ref.x, m.
  double y = 0.0;     ///< RMSE of est.y - ref.y, m.
  double z = 0.0;     ///< RMSE of est.z - ref.z, m.
  double mean = 0.0;  ///< (x + y + z) / 3, m.
};

/// Per-axis RMSE of associated, aligned positions (equal length, not empty).
AxisRmse ComputeAxisRmse(const std::vector<Eigen::Vector3d>& ref,
                         const std::vector<Eigen::Vector3d>& est);

/// APE statistics of one accuracy stratum.
struct Stratum {
  std::string label;                ///< "accuracy < 10 m", "all".
  double threshold_m = 0.0;         ///< Upper bound (exclusive), m; infinity for "all".
  std::size_t count = 0;            ///< Poses in the stratum.
  std::optional<Statistics> stats;  ///< Statistics (absent when the stratum is empty).
};

/// Strata of `errors` by `accuracy_m` (same length) for each threshold, plus "all".
std::vector<Stratum> StratifyByAccuracy(const std::vector<double>& errors,
                                        const std::vector<double>& accuracy_m,
                                        const std::vector<double>& thresholds_m = {10.0, 1.0});

/// Segmentation accuracy score (%) of recovered values against ground truth (equal length,
/// every GT > 0). 100 is perfect; it can be negative when errors exceed the ground truth.
double SegmentationAccuracyScore(const std::vector<double>& ground_truth,
                                 const std::vector<double>& recovered);

/// A north-up elevation raster: cell (row, col) covers x in [x0 + col*cell, x0 + (col+1)*cell),
/// y in (y0 - (row+1)*cell, y0 - row*cell]; values at cell centres; NaN means no data.
struct ElevationRaster {
  std::size_t rows = 0;  ///< Number of rows.
  std::size_t cols = 0;  ///< Number of columns.
  double x0 = 0.0;       ///< x of the left edge, m.
  double y0 = 0.0;       ///< y of the top edge, m.
  double cell_m = 1.0;   ///< Cell size, m.
  std::vector<float> z;  ///< Elevations row-major, m (NaN: no data).
  /// Bilinear elevation at (x, y), nullopt outside or next to a cell without data.
  std::optional<double> Sample(double x, double y) const;
};

/// A profile: a polyline in the raster's plane, sampled every `step_m`.
struct Profile {
  std::string name;                       ///< Label in reports.
  std::vector<Eigen::Vector2d> vertices;  ///< Polyline vertices (x, y), m.
  double step_m = 0.5;                    ///< Sampling step along the line, m.
};

/// Comparison of two rasters along one profile.
struct ProfileComparison {
  std::string name;               ///< The profile's name.
  std::size_t samples = 0;        ///< Samples where both rasters have data.
  double rmse_m = 0.0;            ///< RMSE of b - a, m.
  double bias_m = 0.0;            ///< Mean of b - a, m.
  std::optional<double> pearson;  ///< Pearson r of a and b (absent when either is constant).
};

/// Compares raster `b` against `a` along each profile. Throws kInput when a profile has fewer
/// than 2 valid samples; kInvalidArgument for a malformed raster or profile.
std::vector<ProfileComparison> CompareRastersAlongProfiles(const ElevationRaster& a,
                                                           const ElevationRaster& b,
                                                           const std::vector<Profile>& profiles);

}  // namespace fieldslam::eval
