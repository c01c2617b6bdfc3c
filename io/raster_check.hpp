#pragma once
/// What the raster writers share (internal to io/): raster_io.cpp writes the GeoTIFF,
/// heatmap_png.cpp the PNG heat map; both check the raster and throw errors naming the file.

#include <string>

#include "core/error.hpp"
#include "io/raster_io.hpp"

namespace fieldslam::io {

/// Throws core::Error of `kind` with message `what`, located at the file `path`.
[[noreturn]] void ThrowForFile(core::ErrorKind kind, const std::string& path,
                               const std::string& what);

/// Throws kInvalidArgument naming `path` ("bad raster: ...") unless `raster` has positive
/// dimensions, a positive finite cell size, a finite min_x and max_y, and rows * cols values.
void CheckRaster(const std::string& path, const GridRaster& raster);

}  // namespace fieldslam::io
