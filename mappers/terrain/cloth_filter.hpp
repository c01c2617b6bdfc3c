#pragma once
/// Ground segmentation by the Cloth Simulation Filter (Zhang et al. 2016, Remote Sensing
/// 8(6):501, section 2), written from the paper and the parameters of its library:
///  1. the cloud is turned upside down (z -> -z);
///  2. a cloth of particles spaced `cloth_resolution` is placed above the highest inverted point;
///     each particle's intersection height value (IHV) is the highest inverted point that
///     projects onto it (empty particles take their nearest filled neighbour's);
///  3. each step moves the movable particles by gravity (Verlet: X += (X - X_prev)(1 - damping)
///     + g dt^2), then stops a particle at its IHV (it becomes unmovable), then applies the
///     internal forces between 4-neighbours: the height difference is closed by the fraction the
///     paper's `rigidness` repetitions give (both movable: each moves half that; one movable: it
///     moves all of it), until no particle moves more than `stop_height_m` or `iterations`;
///  4. slope post-processing: movable particles next to unmovable ones that lie within
///     `slope_smooth_height` of their IHV are set to it and made unmovable, growing outward;
///  5. a point whose distance to the cloth (bilinear between particles) is below
///     `class_threshold` is ground.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "mappers/terrain/terrain_options.hpp"

namespace fieldslam::mappers::terrain {

/// The settled cloth in the cloud's own (not inverted) heights.
struct Cloth {
  int cols = 0;            ///< Particles along x.
  int rows = 0;            ///< Particles along y.
  double origin_x = 0.0;   ///< x of particle (0, 0), m.
  double origin_y = 0.0;   ///< y of particle (0, 0), m.
  double spacing_m = 0.0;  ///< Particle spacing, m.
  std::vector<double> z;   ///< Height per particle (row-major, row = y index), m.
  /// Cloth height at (x, y) by bilinear interpolation (clamped at the edges), m.
  double HeightAt(double x, double y) const;
};

/// What the filter found.
struct CsfResult {
  std::vector<std::uint8_t> ground;    ///< 1 per ground point (input order).
  std::size_t ground_points = 0;       ///< Points classified ground.
  int iterations = 0;                  ///< Simulation steps run.
  bool converged = false;              ///< Stopped by stop_height_m before `iterations`.
  std::size_t smoothed_particles = 0;  ///< Particles moved by the slope post-processing.
  Cloth cloth;                         ///< The settled cloth.
};

/// Runs the filter on finite points (the caller drops NaN). Throws kInvalidArgument for
/// options outside their ranges (resolution <= 0, rigidness not 1..3).
CsfResult ClothSimulationFilter(const std::vector<Eigen::Vector3f>& points,
                                const CsfOptions& options);

/// Reclassifies with another threshold against an already settled cloth.
std::vector<std::uint8_t> ClassifyAgainstCloth(const std::vector<Eigen::Vector3f>& points,
                                               const Cloth& cloth, double class_threshold);

}  // namespace fieldslam::mappers::terrain
