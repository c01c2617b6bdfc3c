#pragma once
/// File inputs and outputs of the seed-paper metrics (eval/seed_metrics.hpp) for the command
/// line: width/height series from CSV tables, elevation rasters from ESRI ASCII grids,
/// profiles from text, results as JSON. Errors name the file and line of the offending value.

#include <string>
#include <vector>

#include "eval/seed_metrics.hpp"
#include "io/csv_table.hpp"
#include "io/esri_ascii_grid.hpp"

namespace fieldslam::eval {

/// The segmentation accuracy score of one column.
struct SeriesScore {
  std::string column;           ///< Column name.
  std::size_t count = 0;        ///< Rows scored.
  double score_percent = 0.0;   ///< S = 1/N sum (100 - |GT - RT| / GT * 100), %.
  double mean_abs_error = 0.0;  ///< 1/N sum |GT - RT|, in the column's unit.
  double max_abs_error = 0.0;   ///< max |GT - RT|.
};

/// Scores `column` of `est` against the same column of `gt`, rows paired in order. Throws
/// core::Error kInput: different row counts (naming both files and counts), a missing column,
/// a cell that is not a finite number, a ground truth <= 0 (naming gt's file:line:column).
SeriesScore ScoreSeries(const io::CsvTable& gt, const io::CsvTable& est, const std::string& column);

/// The paper's two series, "width" and "height", those both tables have. Throws kInput when
/// neither is shared (listing both headers: pass the column names explicitly then).
std::vector<std::string> DefaultSeriesColumns(const io::CsvTable& gt, const io::CsvTable& est);

/// JSON: ground_truth, estimate, and per column score_percent, count, mean/max abs error.
std::string SeriesScoresToJson(const std::string& gt_path, const std::string& est_path,
                               const std::vector<SeriesScore>& scores);

/// The grid as an ElevationRaster (no-data cells NaN).
ElevationRaster RasterFromGrid(const io::AsciiGrid& grid);

/// A profile from "x0,y0,x1,y1[,x2,y2...]" or "NAME:x0,y0,...", sampled every `step_m`;
/// unnamed profiles are called "profile K" (K = index + 1). Throws kInvalidArgument for an odd
/// count, fewer than 2 vertices, a non-finite or unparsable number.
Profile ParseProfile(const std::string& text, double step_m, std::size_t index);

/// JSON: the raster paths, the step, and per profile samples, rmse_m, bias_m, pearson (null
/// when either profile is constant).
std::string ProfileComparisonsToJson(const std::string& a_path, const std::string& b_path,
                                     const std::vector<Profile>& profiles,
                                     const std::vector<ProfileComparison>& results);

}  // namespace fieldslam::eval
