#pragma once
/// ESRI ASCII grids (.asc, "AAIGrid"): the plain-text raster format GDAL, QGIS and ArcGIS read
/// and write, used here for elevation models (DSM/DEM).
///
/// Layout: header lines `key value` (keys case-insensitive): ncols, nrows, xllcorner or
/// xllcenter, yllcorner or yllcenter, cellsize, and optionally NODATA_value; then nrows x
/// ncols numbers separated by blanks, the top (northern) row first. *corner gives the outer
/// lower-left corner, *center the centre of the lower-left cell. Cells equal to NODATA_value
/// are "no data" (NaN in `values`).
/// Errors (core::Error kInput, naming file:line): a missing or repeated header key, ncols or
/// nrows not a positive integer, cellsize <= 0, a value that is not a number or not finite
/// (missing cells must use NODATA_value), fewer or more values than nrows x ncols.

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace fieldslam::io {

/// A grid as read. Cell (row, col) covers x in [x_left + col*cell, x_left + (col+1)*cell) and
/// y in (y_top - (row+1)*cell, y_top - row*cell].
struct AsciiGrid {
  std::string source;            ///< Path it was read from.
  std::size_t rows = 0;          ///< nrows.
  std::size_t cols = 0;          ///< ncols.
  double x_left = 0.0;           ///< x of the left edge (xllcorner), map units (m).
  double y_top = 0.0;            ///< y of the top edge (yllcorner + nrows * cellsize).
  double cell_size = 1.0;        ///< cellsize.
  std::optional<double> nodata;  ///< NODATA_value, when given.
  std::vector<double> values;    ///< Row-major, top row first; NaN for no data.
};

/// Parses grid text (`name` is used in error locations).
AsciiGrid ParseEsriAsciiGrid(const std::string& text, const std::string& name);
/// Reads a .asc file. Throws core::Error kNotFound, kIo or kInput.
AsciiGrid ReadEsriAsciiGrid(const std::string& path);

}  // namespace fieldslam::io
