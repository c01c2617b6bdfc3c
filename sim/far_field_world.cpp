// The far-field world: a long, straight stretch of water (a reservoir or a wide river) in a
// valley whose sides carry trees, so that a camera moving along the water sees almost nothing
// nearer than the shores and most of its features 20-150 m away, the depths of a KITTI highway
// drive. The water itself is nearly textureless.
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/units.hpp"
#include "sim/random.hpp"
#include "sim/scene.hpp"

namespace fieldslam::sim {

namespace {

[[noreturn]] void Reject(const std::string& key, const std::string& message) {
  core::ErrorLocation loc;
  loc.key = key;
  throw core::Error(core::ErrorKind::kConfig, loc, message);
}

// Distance (m) from (x, y) to the water rectangle [x0, x1] x [-w, w]; 0 on the water.
double DistanceToWater(double x, double y, double x0, double x1, double w) {
  const double dx = std::max({x0 - x, 0.0, x - x1});
  const double dy = std::max(std::abs(y) - w, 0.0);
  return std::hypot(dx, dy);
}

}  // namespace

Scene BuildFarFieldScene(const SimOptions& options, const core::LocalEnuFrame& /*enu*/) {
  const FarFieldOptions& o = options.far_field;
  const auto seed = static_cast<std::uint64_t>(options.seed);
  if (o.tree_height_max_m < o.tree_height_min_m || o.crown_radius_max_m < o.crown_radius_min_m) {
    Reject("sim.far_field", "each *_max must be >= its *_min");
  }
  const auto& tr = options.trajectory;
  const std::string type = tr.type == "auto" ? "straight" : tr.type;
  const double budget = RouteBudget(options);
  // The water spans x in [-start, length]; the route starts at x = 0 and keeps the far shore
  // at least one shore distance ahead.
  const double start = o.water_half_width_m;
  const double w = o.water_half_width_m;
  if (type == "straight" && budget > o.length_m - w) {
    Reject("sim.far_field.length_m", "the route (" + Fixed(budget, 1) +
                                         " m: speed x moving time) does not fit the water (" +
                                         Fixed(o.length_m, 1) + " m, the last " + Fixed(w, 1) +
                                         " m kept ahead): lengthen the water or shorten the run");
  }
  if (std::abs(tr.lateral_offset_m) + o.curve_amplitude_m >= w) {
    Reject("sim.trajectory.lateral_offset_m",
           "the route (offset plus sim.far_field.curve_amplitude_m) must stay over the water");
  }
  const double res = o.grid_resolution_m;
  const double x0 = -start - o.extent_m, y0 = -w - o.extent_m;
  const int nx = static_cast<int>(std::ceil((o.length_m + start + 2.0 * o.extent_m) / res)) + 1;
  const int ny = static_cast<int>(std::ceil((2.0 * (w + o.extent_m)) / res)) + 1;
  if (static_cast<double>(nx) * ny > 4.0e8) {
    Reject("sim.far_field.grid_resolution_m", "the heightfield would exceed 4e8 cells");
  }
  auto world = std::make_shared<World>(x0, y0, res, nx, ny);
  const double slope = std::tan(core::DegToRad(o.valley_slope_deg));
  const std::uint64_t hs = StreamSeed(seed, 801), rs = StreamSeed(seed, 802);
  // Land rises from a 0.5 m bank away from the water, with rolling hills on top.
  auto terrain = [&](double x, double y) {
    const double d = DistanceToWater(x, y, -start, o.length_m, w);
    if (d <= 0.0) return 0.0;
    const double ramp = std::min(1.0, d / 3.0);  // no hills at the water's edge
    return 0.5 * ramp + slope * d +
           ramp * (o.hill_amplitude_m * FractalNoise2(x, y, 60.0, 2, hs) +
                   0.1 * FractalNoise2(x, y, 2.0, 2, rs));
  };
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double x = world->X(ix), y = world->Y(iy);
      const bool water = DistanceToWater(x, y, -start, o.length_m, w) <= 0.0;
      world->SetNode(ix, iy, static_cast<float>(terrain(x, y)), water ? kClassWater : kClassGround);
    }
  }
  // Trees on the land, none on the water or within 2 m of it.
  Rng rng(StreamSeed(seed, 803));
  const double area_ha = (nx - 1) * res * (ny - 1) * res / 1e4;
  const int n_trees = static_cast<int>(std::lround(o.trees_per_ha * area_ha));
  std::string trees = "id,x_m,y_m,z_base_m,height_m,crown_radius_m\n";
  int id = 0;
  for (int k = 0; k < n_trees; ++k) {
    const double x = rng.Uniform(x0 + 1.0, x0 + (nx - 2) * res);
    const double y = rng.Uniform(y0 + 1.0, y0 + (ny - 2) * res);
    const double height = rng.Uniform(o.tree_height_min_m, o.tree_height_max_m);
    const double crown_r = rng.Uniform(o.crown_radius_min_m, o.crown_radius_max_m);
    if (DistanceToWater(x, y, -start, o.length_m, w) < 2.0 + crown_r) continue;
    const double z0 = terrain(x, y);
    const double crown_base = 0.4 * height;
    Primitive trunk;
    trunk.shape = Primitive::Shape::kCylinder;
    trunk.cls = kClassTrunk;
    const double dbh = 0.3 + 0.02 * height;
    trunk.center = Eigen::Vector3d(x, y, z0 + 0.5 * (crown_base + 0.5 - 0.3));
    trunk.radii = Eigen::Vector3d(0.5 * dbh, 0.5 * dbh, 0.5 * (crown_base + 0.5 + 0.3));
    world->AddPrimitive(trunk);
    Primitive crown;
    crown.cls = kClassCrown;
    crown.center = Eigen::Vector3d(x, y, z0 + 0.5 * (crown_base + height));
    crown.radii = Eigen::Vector3d(crown_r, crown_r, 0.5 * (height - crown_base));
    world->AddPrimitive(crown);
    trees += std::to_string(id++) + "," + Fixed(x, 3) + "," + Fixed(y, 3) + "," + Fixed(z0, 3) +
             "," + Fixed(height, 3) + "," + Fixed(crown_r, 3) + "\n";
  }
  world->Finalize();
  Scene scene;
  scene.world = world;
  // A platform that holds its attitude (a boat, a car, a gimballed camera): level, heading
  // along the route, which bends gently across the water (a straight path would leave an SE(3)
  // alignment of the trajectory undetermined).
  scene.route.attitude = AttitudeMode::kLevel;
  if (type == "straight") {
    const int n = std::max(1, static_cast<int>(std::ceil(budget / 0.5)));
    for (int k = 0; k <= n; ++k) {
      const double x = budget * k / n;
      scene.route.points.emplace_back(
          x,
          tr.lateral_offset_m +
              o.curve_amplitude_m * std::sin(2.0 * M_PI * x / o.curve_wavelength_m),
          tr.height_m);
    }
  } else if (type == "static") {
    scene.route.points = {Eigen::Vector3d(0.0, tr.lateral_offset_m, tr.height_m)};
    scene.route.fixed_yaw = true;
  } else {
    Reject("sim.trajectory.type", "trajectory '" + type +
                                      "' does not fit the far_field world (use straight or "
                                      "static)");
  }
  std::string terrain_csv = "x_m,y_m,z_m\n";
  for (double y = y0; y <= y0 + (ny - 1) * res + 1e-9; y += 5.0) {
    for (double x = x0; x <= x0 + (nx - 1) * res + 1e-9; x += 5.0) {
      terrain_csv += Fixed(x, 1) + "," + Fixed(y, 1) + "," + Fixed(world->HeightAt(x, y), 3) + "\n";
    }
  }
  scene.layers.push_back({"trees.csv", trees});
  scene.layers.push_back({"terrain.csv", terrain_csv});
  return scene;
}

}  // namespace fieldslam::sim
