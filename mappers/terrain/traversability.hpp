#pragma once
/// Traversability for a ground robot, the two ways of the fire-mitigation paper:
///  - the heuristic: per cell (1 m), non-ground / ground point ratio > 0.3 -> 0, else 1;
///  - a Mamdani fuzzy system at 0.3 m: inputs roughness {SMOOTH, ROUGH, ROCKY} (m) and slope
///    {FLAT, SLOPED, STEEP} (deg), output traversability {LOW, MEDIUM, HIGH} on [0, 1], all
///    Gaussian-combination (gauss2mf) memberships; rules FLAT & SMOOTH -> HIGH,
///    STEEP | ROCKY -> LOW, FLAT & ROUGH -> MEDIUM, SLOPED & SMOOTH -> MEDIUM,
///    SLOPED & ROUGH -> MEDIUM (AND = min, OR = max, implication min, aggregation max);
///    centroid defuzzification; cost = 1 - traversability.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "io/raster_io.hpp"
#include "mappers/terrain/terrain_options.hpp"

namespace fieldslam::mappers::terrain {

/// Membership of x in a gauss2mf set.
double Membership(const FuzzySet& set, double x);

/// The output class whose membership is largest at a crisp value.
enum class TraversabilityClass { kLow = 0, kMedium = 1, kHigh = 2 };

/// The fuzzy system with its memberships (built once from the options).
class FuzzyTraversability {
 public:
  /// Throws kConfig when a membership list is not [sigma1, mu1, sigma2, mu2] with sigmas > 0.
  explicit FuzzyTraversability(const TraversabilityOptions& options);
  /// Crisp traversability in [0, 1] of a cell with this roughness (m) and slope (deg).
  double Evaluate(double roughness_m, double slope_deg) const;
  /// The output class of a crisp value.
  TraversabilityClass Classify(double traversability) const;

 private:
  FuzzySet smooth_, rough_, rocky_, flat_, sloped_, steep_, low_, medium_, high_;
};

/// Heuristic traversability per cell: 0/1, NaN without points. `ground` flags the points;
/// non-ground points count only up to `max_height_m` above `dem` (the canopy does not block).
io::GridRaster HeuristicTraversability(const std::vector<Eigen::Vector3f>& points,
                                       const std::vector<std::uint8_t>& ground,
                                       const io::GridRaster& dem, io::GridRaster grid,
                                       double max_ratio, double max_height_m);

/// The points the fuzzy system's plane fits use: ground points and non-ground points up to
/// `max_height_m` above the DEM (1 per used point).
std::vector<std::uint8_t> SurfacePoints(const std::vector<Eigen::Vector3f>& points,
                                        const std::vector<std::uint8_t>& ground,
                                        const io::GridRaster& dem, double max_height_m);

}  // namespace fieldslam::mappers::terrain
