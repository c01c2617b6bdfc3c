#pragma once
/// The rasters of the terrain layer over an io::GridRaster (north-up, row 0 northernmost; NaN
/// marks an empty cell): per-cell mean and maximum heights (DEM from ground points, DSM from
/// all points), hole filling with a mask, slope of a height raster (Horn's 3x3 gradient), local
/// plane fits of the points (slope and roughness = standard deviation of the residuals), and a
/// hillshade.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "io/raster_io.hpp"

namespace fieldslam::mappers::terrain {

/// An empty (all-NaN) grid of `cell_m` covering the x-y box [lo, hi] (at least one cell).
io::GridRaster MakeGrid(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell_m);
/// The grid's cell of (x, y), or nullopt outside.
std::optional<std::size_t> CellOf(const io::GridRaster& grid, double x, double y);
/// Centre of cell `index` (x, y), m.
Eigen::Vector2d CellCentre(const io::GridRaster& grid, std::size_t index);
/// The value of the cell under (x, y) (NaN outside or empty).
float ValueAt(const io::GridRaster& grid, double x, double y);

/// Which points a raster uses: all when empty, else those with select[i] != 0.
using PointSelect = std::vector<std::uint8_t>;

/// Mean z per cell of the selected points (the DEM from ground points).
io::GridRaster CellMean(const std::vector<Eigen::Vector3f>& points, const PointSelect& select,
                        io::GridRaster grid);
/// Maximum z per cell of the selected points (the DSM).
io::GridRaster CellMax(const std::vector<Eigen::Vector3f>& points, const PointSelect& select,
                       io::GridRaster grid);

/// Fills empty cells up to `max_cells` cells from a filled one: each ring takes the mean of its
/// filled 8-neighbours, then 100 Gauss-Seidel sweeps of the Laplacian over the filled cells
/// (measured cells fixed) smooth them towards the harmonic interpolant. Returns the mask (1: filled
/// by interpolation, 0: measured or still empty).
std::vector<std::uint8_t> FillHoles(io::GridRaster& raster, int max_cells);

/// Slope of a height raster, degrees (Horn's method; edge and empty neighbours take the centre
/// value; empty centre: NaN).
io::GridRaster SlopeDegrees(const io::GridRaster& heights);

/// Local plane fits per cell over the (2w+1)^2 cells around it.
struct PlaneFitRasters {
  io::GridRaster slope_deg;    ///< Slope of the fitted plane, degrees.
  io::GridRaster roughness_m;  ///< Standard deviation of the residuals to it, m.
  io::GridRaster count;        ///< Points in the window.
};
/// Fits z = a + b x + c y to the selected points of each window (`min_points` or more points,
/// not collinear; otherwise NaN).
PlaneFitRasters FitLocalPlanes(const std::vector<Eigen::Vector3f>& points,
                               const PointSelect& select, const io::GridRaster& grid, int window,
                               int min_points);

/// Hillshade in [0, 1] (sun azimuth 315 deg, altitude 45 deg; NaN where the heights are).
io::GridRaster Hillshade(const io::GridRaster& heights);

/// The raster's finite cells (count).
std::size_t FiniteCells(const io::GridRaster& raster);

}  // namespace fieldslam::mappers::terrain
