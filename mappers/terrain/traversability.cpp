#include "mappers/terrain/traversability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "mappers/terrain/terrain_grid.hpp"

namespace fieldslam::mappers::terrain {

FuzzySet ToFuzzySet(const std::vector<double>& list, const std::string& name) {
  if (list.size() != 4 || !(list[0] > 0.0) || !(list[2] > 0.0) || !(list[1] <= list[3])) {
    core::ErrorLocation at;
    at.key = "terrain.traversability." + name;
    throw core::Error(core::ErrorKind::kConfig, at,
                      "a membership is [sigma1, mu1, sigma2, mu2] with sigma1, sigma2 > 0 and "
                      "mu1 <= mu2");
  }
  return FuzzySet{list[0], list[1], list[2], list[3]};
}

double Membership(const FuzzySet& s, double x) {
  if (x < s.mu1) return std::exp(-0.5 * std::pow((x - s.mu1) / s.sigma1, 2));
  if (x > s.mu2) return std::exp(-0.5 * std::pow((x - s.mu2) / s.sigma2, 2));
  return 1.0;
}

FuzzyTraversability::FuzzyTraversability(const TraversabilityOptions& o)
    : smooth_(ToFuzzySet(o.smooth, "smooth")),
      rough_(ToFuzzySet(o.rough, "rough")),
      rocky_(ToFuzzySet(o.rocky, "rocky")),
      flat_(ToFuzzySet(o.flat, "flat")),
      sloped_(ToFuzzySet(o.sloped, "sloped")),
      steep_(ToFuzzySet(o.steep, "steep")),
      low_(ToFuzzySet(o.low, "low")),
      medium_(ToFuzzySet(o.medium, "medium")),
      high_(ToFuzzySet(o.high, "high")) {}

double FuzzyTraversability::Evaluate(double roughness_m, double slope_deg) const {
  const double sm = Membership(smooth_, roughness_m), ro = Membership(rough_, roughness_m);
  const double rk = Membership(rocky_, roughness_m);
  const double fl = Membership(flat_, slope_deg), sl = Membership(sloped_, slope_deg);
  const double st = Membership(steep_, slope_deg);
  const double w_high = std::min(fl, sm);
  const double w_low = std::max(st, rk);
  const double w_medium = std::max({std::min(fl, ro), std::min(sl, sm), std::min(sl, ro)});
  constexpr int kSamples = 201;
  double num = 0.0, den = 0.0;
  for (int k = 0; k < kSamples; ++k) {
    const double y = static_cast<double>(k) / (kSamples - 1);
    const double mu =
        std::max({std::min(w_low, Membership(low_, y)), std::min(w_medium, Membership(medium_, y)),
                  std::min(w_high, Membership(high_, y))});
    num += mu * y;
    den += mu;
  }
  return den > 1e-12 ? num / den : 0.0;  // no rule fires: not traversable
}

TraversabilityClass FuzzyTraversability::Classify(double t) const {
  const double l = Membership(low_, t), m = Membership(medium_, t), h = Membership(high_, t);
  if (h >= m && h >= l) return TraversabilityClass::kHigh;
  if (m >= l) return TraversabilityClass::kMedium;
  return TraversabilityClass::kLow;
}

std::vector<std::uint8_t> SurfacePoints(const std::vector<Eigen::Vector3f>& points,
                                        const std::vector<std::uint8_t>& ground,
                                        const io::GridRaster& dem, double max_height_m) {
  std::vector<std::uint8_t> use(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (ground[i]) {
      use[i] = 1;
      continue;
    }
    const float z = ValueAt(dem, points[i].x(), points[i].y());
    use[i] = std::isfinite(z) && points[i].z() - z <= max_height_m ? 1 : 0;
  }
  return use;
}

io::GridRaster HeuristicTraversability(const std::vector<Eigen::Vector3f>& points,
                                       const std::vector<std::uint8_t>& ground,
                                       const io::GridRaster& dem, io::GridRaster grid,
                                       double max_ratio, double max_height_m) {
  std::vector<int> n_ground(grid.values.size(), 0), n_other(grid.values.size(), 0);
  const std::vector<std::uint8_t> use = SurfacePoints(points, ground, dem, max_height_m);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!use[i]) continue;
    const auto cell = CellOf(grid, points[i].x(), points[i].y());
    if (!cell) continue;
    ++(ground[i] ? n_ground : n_other)[*cell];
  }
  for (std::size_t c = 0; c < grid.values.size(); ++c) {
    if (n_ground[c] + n_other[c] == 0) {
      grid.values[c] = std::numeric_limits<float>::quiet_NaN();
    } else {
      const bool blocked = n_ground[c] == 0 || n_other[c] > max_ratio * n_ground[c];
      grid.values[c] = blocked ? 0.0f : 1.0f;
    }
  }
  return grid;
}

}  // namespace fieldslam::mappers::terrain

namespace fieldslam::mappers::terrain {

void TraversabilityOptions::Visit(core::ConfigVisitor& v) {
  using core::Spec;
  v.Field("heuristic_cell_m", heuristic_cell_m,
          Spec("m", "cell of the point-ratio heuristic (paper: 1 m)").Range(0.01, 1000));
  v.Field("heuristic_max_ratio", heuristic_max_ratio,
          Spec("", "heuristic: non-ground / ground points above this -> not traversable (0.3)")
              .Min(0.0));
  v.Field("obstacle_max_height_m", obstacle_max_height_m,
          Spec("m",
               "non-ground points higher than this above the DEM (canopy) are ignored by both "
               "methods")
              .Min(0.0));
  v.Field("fuzzy_cell_m", fuzzy_cell_m,
          Spec("m", "cell of the fuzzy traversability (paper: 0.3 m)").Range(0.01, 1000));
  v.Field("fuzzy_window_cells", fuzzy_window_cells,
          Spec("cells", "fuzzy inputs: plane fit over (2w+1)^2 cells").Range(0, 10));
  v.Field("fuzzy_min_points", fuzzy_min_points,
          Spec("points", "fuzzy inputs: fewer points in the window give no value").Range(3, 1e6));
  const std::string m = "gauss2mf [sigma1, mu1, sigma2, mu2]";
  v.Field("smooth", smooth, Spec("m", "roughness SMOOTH, " + m));
  v.Field("rough", rough, Spec("m", "roughness ROUGH, " + m));
  v.Field("rocky", rocky, Spec("m", "roughness ROCKY, " + m));
  v.Field("flat", flat, Spec("deg", "slope FLAT, " + m));
  v.Field("sloped", sloped, Spec("deg", "slope SLOPED, " + m));
  v.Field("steep", steep, Spec("deg", "slope STEEP, " + m));
  v.Field("low", low, Spec("", "traversability LOW on [0, 1], " + m));
  v.Field("medium", medium, Spec("", "traversability MEDIUM on [0, 1], " + m));
  v.Field("high", high, Spec("", "traversability HIGH on [0, 1], " + m));
}

}  // namespace fieldslam::mappers::terrain
