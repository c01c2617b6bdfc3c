#pragma once
/// DSM against DSM, as the DSM paper compares a LiDAR DSM with a photogrammetric one: rasters
/// of any GDAL format (GeoTIFF, ESRI ASCII grid, ...), B resampled onto A's grid (bilinear at
/// A's cell centres), RMSE, bias (B - A) and Pearson r over all cells and per profile band (A's
/// cells whose centres lie within width / 2 of a polyline; the paper's 12 cm profiles), and an
/// SVG plot of both elevations along each profile.

#include <string>
#include <vector>

#include "eval/seed_metrics.hpp"

namespace fieldslam::eval {

/// Reads a north-up single-band raster (io::ReadRaster: any GDAL format, nodata -> NaN). Throws
/// kNotFound, or kInput naming the file when it cannot be read or is rotated or has non-square
/// cells.
ElevationRaster ReadElevationRaster(const std::string& path);

/// One comparison with the A elevations and B - A of its samples kept for plots.
struct BandComparison {
  ProfileComparison stats;         ///< RMSE, bias, Pearson r, samples.
  std::vector<double> distance_m;  ///< Along the profile (empty for the whole grid), m.
  std::vector<double> a_m, b_m;    ///< Elevations of A and B, m.
};

/// B resampled onto A's grid, every cell where both have data. Throws kInput below 2 samples.
BandComparison CompareOnGrid(const ElevationRaster& a, const ElevationRaster& b);

/// Per profile: A's cells within width_m / 2 of the polyline, B sampled at their centres,
/// ordered by distance along the line. Throws kInput below 2 samples, kInvalidArgument for a
/// profile with fewer than 2 vertices or a width <= 0.
std::vector<BandComparison> CompareAlongBands(const ElevationRaster& a, const ElevationRaster& b,
                                              const std::vector<Profile>& profiles, double width_m);

/// An SVG plot of A and B along each profile (one panel per profile).
std::string ProfilePlotSvg(const std::vector<BandComparison>& bands);

}  // namespace fieldslam::eval
