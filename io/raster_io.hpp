#pragma once
/// 2-D raster layers written for GIS and for people: a single-band Float32 GeoTIFF (GDAL)
/// georeferenced in the run's local ENU frame, and a PNG heat map with a legend (OpenCV).
/// Both files are written atomically (a temporary file in the same folder, renamed into place
/// when complete), so an interrupted run never leaves a half-written file under the final name.
/// The library never prints: GDAL's own messages go into the thrown core::Error.

#include <optional>
#include <string>
#include <vector>

#include "core/geodesy.hpp"

namespace fieldslam::io {

/// A north-up grid of float values in a local metric frame (x east, y north, metres). Cell
/// (row, col) covers x in [min_x + col * cell_m, min_x + (col + 1) * cell_m] and y in
/// [max_y - (row + 1) * cell_m, max_y - row * cell_m].
struct GridRaster {
  int cols = 0;               ///< Number of columns (west to east), > 0.
  int rows = 0;               ///< Number of rows (north to south), > 0.
  double cell_m = 0.0;        ///< Cell size, m, > 0.
  double min_x = 0.0;         ///< x of the grid's west edge, m.
  double max_y = 0.0;         ///< y of the grid's north edge, m (row 0 is the northernmost).
  std::vector<float> values;  ///< rows * cols values, row-major, row 0 first.
  float nodata = -9999.0f;    ///< Value of empty cells (NaN cells are empty too).
};

/// Writes `raster` as a single-band Float32 GeoTIFF (DEFLATE, floating-point predictor),
/// georeferenced in the local ENU frame whose origin is `origin` (WGS84): the geotransform is
/// (min_x, cell_m, 0, max_y, 0, -cell_m) in ENU metres, and the CRS is the ellipsoidal
/// orthographic projection centred at the origin (`+proj=ortho +lat_0 +lon_0 +datum=WGS84`,
/// EPSG method 9840). That projection is the orthogonal projection of the ellipsoid onto the
/// tangent plane at the origin, i.e. exactly ENU east/north for points on the ellipsoid (h = 0).
/// A point at ellipsoidal height h, d metres east or north of the origin, lands about h * d / R
/// from its ENU position along that axis (R = 6371 km; the normals tilt by d / R): 0.8 mm at
/// h = 50 m, d = 100 m, so well under a centimetre over a field of a few hundred metres near sea
/// level; 7.7 mm per 100 m at h = 490 m (measured). The band's nodata value is `raster.nodata`
/// and its description `description`. Throws core::Error naming `path`: kInvalidArgument for a
/// bad raster (dimensions, cell size, values size) or origin, kIo when GDAL cannot create or
/// write the file (with GDAL's message).
void WriteGeoTiff(const std::string& path, const GridRaster& raster, const core::Geodetic& origin,
                  const std::string& description);

/// A raster read back from a file: the grid with its georeferencing and CRS.
struct GeoRaster {
  GridRaster grid;          ///< Values (nodata cells NaN); grid.nodata is the file's nodata value.
  bool has_nodata = false;  ///< Whether the band declares a nodata value.
  std::string crs_wkt;      ///< The CRS as WKT ("" when the file has none).
};

/// Reads band 1 of any raster GDAL opens (GeoTIFF, ESRI ASCII grid, ...) as Float32: a north-up
/// grid with square cells (the geotransform's origin and cell size, m or CRS units), its nodata
/// value (cells equal to it, and non-finite cells, become NaN) and its CRS. Throws core::Error
/// naming `path`: kNotFound when it does not exist, kInput when GDAL cannot read it or it has no
/// geotransform, is rotated or has non-square cells (with GDAL's message).
GeoRaster ReadRaster(const std::string& path);

/// How a heat map is drawn. Text is drawn with OpenCV's Hershey font, which has ASCII only: a
/// few common symbols are spelled out ("°" -> "deg", "µ" -> "u"), "²", "³" and exponents
/// written "^2" or "^-1" are drawn as superscripts, other non-ASCII characters as '?'.
struct HeatmapStyle {
  std::string title;          ///< Drawn above the map ("" for none).
  std::string unit;           ///< Unit of the values, drawn above the colour bar ("" for none).
  std::optional<double> min;  ///< Value at the bottom of the colour bar; default the data min.
  std::optional<double> max;  ///< Value at the top of the colour bar; default the data max.
  int pixels_per_cell = 0;    ///< Map pixels per cell; 0: auto (map >= ~600 px wide).
  bool north_arrow = true;    ///< Draw "N" and an arrow (false when y is not north).
};

/// Writes a PNG heat map of `raster`: the cells in the viridis colour map (values outside
/// [min, max] clipped, nodata cells light grey), a vertical colour bar at the right with the
/// min, max and 3 intermediate tick labels, the unit and a north arrow above it, the title on
/// top, a scale bar in metres at the bottom left. Throws core::Error naming
/// `path`: kInvalidArgument for a bad raster or style (min > max, pixels_per_cell < 0, an image
/// over 100 megapixels), kIo when the file cannot be written.
void WriteHeatmapPng(const std::string& path, const GridRaster& raster, const HeatmapStyle& style);

}  // namespace fieldslam::io
