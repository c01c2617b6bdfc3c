// The forest world: sloped rough terrain, trees (trunk cylinder + crown ellipsoid) at known
// positions kept out of a corridor around the flight path, low vegetation (fuel) clumps, and
// a canopy-cover grid that degrades GNSS.
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "core/units.hpp"
#include "sim/random.hpp"
#include "sim/scene.hpp"

namespace fieldslam::sim {

namespace {

double DistanceToPolyline(const Eigen::Vector2d& p, const std::vector<Eigen::Vector3d>& line) {
  double best = 1e18;
  for (std::size_t i = 1; i < line.size(); ++i) {
    const Eigen::Vector2d a = line[i - 1].head<2>(), b = line[i].head<2>();
    const Eigen::Vector2d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(1e-12, ab.squaredNorm()), 0.0, 1.0);
    best = std::min(best, (a + t * ab - p).norm());
  }
  return best;
}

}  // namespace

Scene BuildForestScene(const SimOptions& options, const core::LocalEnuFrame& /*enu*/) {
  const ForestOptions& o = options.forest;
  const auto seed = static_cast<std::uint64_t>(options.seed);
  if (o.dbh_max_m < o.dbh_min_m || o.tree_height_max_m < o.tree_height_min_m ||
      o.crown_radius_max_m < o.crown_radius_min_m) {
    core::ErrorLocation loc;
    loc.key = "sim.forest";
    throw core::Error(core::ErrorKind::kConfig, loc, "each *_max must be >= its *_min");
  }
  const double res = o.grid_resolution_m;
  const int nx = static_cast<int>(std::ceil(o.size_x_m / res)) + 1;
  const int ny = static_cast<int>(std::ceil(o.size_y_m / res)) + 1;
  auto world = std::make_shared<World>(0.0, 0.0, res, nx, ny);
  const double slope = std::tan(core::DegToRad(o.slope_deg));
  const std::uint64_t hs = StreamSeed(seed, 601), rs = StreamSeed(seed, 602);
  auto terrain = [&](double x, double y) {
    return slope * y + o.hill_amplitude_m * FractalNoise2(x, y, 30.0, 2, hs) +
           o.roughness_m * FractalNoise2(x, y, 1.2, 3, rs);
  };
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      world->SetNode(ix, iy, static_cast<float>(terrain(world->X(ix), world->Y(iy))), kClassGround);
    }
  }
  Scene scene;
  // Route first, so that trees keep out of its corridor.
  const auto& tr = options.trajectory;
  const std::string type = tr.type == "auto" ? "under_canopy" : tr.type;
  const double budget = RouteBudget(options);
  const Eigen::Vector2d centre(0.5 * o.size_x_m, 0.5 * o.size_y_m);
  if (type == "under_canopy") {
    // Closed loops around the centre with a wobbling radius; ends where it started.
    const double r_max = 0.35 * std::min(o.size_x_m, o.size_y_m);
    // A long run loops (closed, so the start is revisited); a short one flies an open arc.
    const double lap_budget = std::max(0.0, budget - tr.overrun_m);
    const bool closed = lap_budget >= 2.0 * M_PI * 8.0;
    const int laps = std::max(1, static_cast<int>(std::ceil(lap_budget / (2.0 * M_PI * r_max))));
    const double r = closed ? std::clamp(lap_budget / (2.0 * M_PI * laps), 8.0, r_max) : r_max;
    const double span = closed ? 2.0 * M_PI * laps + tr.overrun_m / r : budget / r;
    const int n = std::max(2, static_cast<int>(std::ceil(span / (2.0 * M_PI) * 720.0)));
    for (int k = 0; k <= n; ++k) {
      const double phi = span * k / n;
      const double rr = r * (1.0 + 0.12 * std::sin(3.0 * phi));
      const Eigen::Vector2d p = centre + rr * Eigen::Vector2d(std::cos(phi), std::sin(phi));
      scene.route.points.emplace_back(p.x(), p.y(), 0.0);
    }
  } else if (type == "lawnmower") {
    scene.route.points = LawnmowerRoute(5.0, o.size_x_m - 5.0, 5.0, o.size_y_m - 5.0, 0.0,
                                        tr.lane_spacing_m, budget);
  } else if (type == "static") {
    scene.route.points = {Eigen::Vector3d(centre.x(), centre.y(), 0.0)};
  } else {
    core::ErrorLocation loc;
    loc.key = "sim.trajectory.type";
    throw core::Error(core::ErrorKind::kConfig, loc,
                      "trajectory '" + type +
                          "' does not fit the forest world (use under_canopy, "
                          "lawnmower or static)");
  }
  // Height above the terrain, smoothed over +-3 m so the path does not copy the roughness.
  const bool above_canopy = type == "lawnmower";
  for (auto& p : scene.route.points) {
    double h = 0.0;
    int c = 0;
    for (double dx = -3; dx <= 3; dx += 1.5) {
      for (double dy = -3; dy <= 3; dy += 1.5, ++c) h += terrain(p.x() + dx, p.y() + dy);
    }
    p.z() = h / c + tr.height_m + (above_canopy ? o.tree_height_max_m : 0.0);
  }
  // Trees.
  Rng rng(StreamSeed(seed, 603));
  const int n_trees = static_cast<int>(std::lround(o.trees_per_ha * o.size_x_m * o.size_y_m / 1e4));
  std::vector<Eigen::Vector3d> placed;  // x, y, dbh
  std::string trees = "id,x_m,y_m,z_base_m,dbh_m,height_m,crown_radius_m,crown_base_m\n";
  std::vector<float> cover;
  const int cnx = static_cast<int>(std::ceil(o.size_x_m)),
            cny = static_cast<int>(std::ceil(o.size_y_m));
  cover.assign(static_cast<std::size_t>(cnx) * static_cast<std::size_t>(cny), 0.0f);
  int id = 0;
  for (int attempt = 0; attempt < n_trees * 30 && id < n_trees; ++attempt) {
    const Eigen::Vector2d p(rng.Uniform(1.0, o.size_x_m - 1.0), rng.Uniform(1.0, o.size_y_m - 1.0));
    const double dbh = rng.Uniform(o.dbh_min_m, o.dbh_max_m);
    if (type == "under_canopy" &&
        DistanceToPolyline(p, scene.route.points) < o.corridor_half_width_m + 0.5 * dbh) {
      continue;
    }
    bool close = false;
    for (const auto& q : placed)
      close = close || (q.head<2>() - p).norm() < 1.5 + 0.5 * (dbh + q.z());
    if (close) continue;
    placed.emplace_back(p.x(), p.y(), dbh);
    const double height = rng.Uniform(o.tree_height_min_m, o.tree_height_max_m);
    const double crown_r = rng.Uniform(o.crown_radius_min_m, o.crown_radius_max_m);
    const double crown_base = o.crown_base_fraction * height;
    const double z0 = terrain(p.x(), p.y());
    Primitive trunk;
    trunk.shape = Primitive::Shape::kCylinder;
    trunk.cls = kClassTrunk;
    const double trunk_top = z0 + 0.5 * (crown_base + height);
    trunk.center = Eigen::Vector3d(p.x(), p.y(), 0.5 * (z0 - 0.3 + trunk_top));
    trunk.radii = Eigen::Vector3d(0.5 * dbh, 0.5 * dbh, 0.5 * (trunk_top - z0 + 0.3));
    world->AddPrimitive(trunk);
    Primitive crown;
    crown.cls = kClassCrown;
    crown.center = Eigen::Vector3d(p.x(), p.y(), z0 + 0.5 * (crown_base + height));
    crown.radii = Eigen::Vector3d(crown_r, crown_r, 0.5 * (height - crown_base));
    world->AddPrimitive(crown);
    trees += std::to_string(id++) + "," + Fixed(p.x(), 4) + "," + Fixed(p.y(), 4) + "," +
             Fixed(z0, 4) + "," + Fixed(dbh, 4) + "," + Fixed(height, 3) + "," + Fixed(crown_r, 3) +
             "," + Fixed(crown_base, 3) + "\n";
    for (int cy = std::max(0, static_cast<int>(p.y() - crown_r));
         cy < std::min(cny, static_cast<int>(p.y() + crown_r) + 1); ++cy) {
      for (int cx = std::max(0, static_cast<int>(p.x() - crown_r));
           cx < std::min(cnx, static_cast<int>(p.x() + crown_r) + 1); ++cx) {
        const double d = (Eigen::Vector2d(cx + 0.5, cy + 0.5) - p).norm() / crown_r;
        if (d < 1.0) {
          float& c = cover[static_cast<std::size_t>(cy) * static_cast<std::size_t>(cnx) +
                           static_cast<std::size_t>(cx)];
          c = std::min(1.0f, c + static_cast<float>(1.0 - d * d));
        }
      }
    }
  }
  // Fuel: low vegetation clumps.
  const int n_fuel =
      static_cast<int>(std::lround(o.fuel_per_100m2 * o.size_x_m * o.size_y_m / 100.0));
  for (int k = 0; k < n_fuel; ++k) {
    Primitive f;
    f.cls = kClassFuel;
    const double x = rng.Uniform(0.5, o.size_x_m - 0.5), y = rng.Uniform(0.5, o.size_y_m - 0.5);
    f.radii =
        Eigen::Vector3d(rng.Uniform(0.2, 0.7), rng.Uniform(0.2, 0.7), rng.Uniform(0.15, 0.45));
    f.center = Eigen::Vector3d(x, y, terrain(x, y) + 0.3 * f.radii.z());
    world->AddPrimitive(f);
  }
  world->SetCanopyCover(cover, cnx, cny, 1.0);
  world->Finalize();
  scene.world = world;
  std::string terrain_csv = "x_m,y_m,z_m\n";
  for (double y = 0.0; y <= o.size_y_m + 1e-9; y += 0.5) {
    for (double x = 0.0; x <= o.size_x_m + 1e-9; x += 0.5) {
      terrain_csv += Fixed(x, 2) + "," + Fixed(y, 2) + "," + Fixed(world->HeightAt(x, y), 4) + "\n";
    }
  }
  std::string cover_csv = "x_m,y_m,canopy_cover\n";
  for (int cy = 0; cy < cny; ++cy) {
    for (int cx = 0; cx < cnx; ++cx) {
      cover_csv += Fixed(cx + 0.5, 1) + "," + Fixed(cy + 0.5, 1) + "," +
                   Fixed(cover[static_cast<std::size_t>(cy) * static_cast<std::size_t>(cnx) +
                               static_cast<std::size_t>(cx)],
                         3) +
                   "\n";
    }
  }
  scene.layers.push_back({"trees.csv", trees});
  scene.layers.push_back({"terrain.csv", terrain_csv});
  scene.layers.push_back({"canopy_cover.csv", cover_csv});
  return scene;
}

}  // namespace fieldslam::sim
