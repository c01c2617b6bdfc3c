// The crop-field world: rows of plants (ellipsoids) on nearly planar soil, random weeds.
#include <algorithm>
#include <cmath>

#include "core/error.hpp"
#include "sim/random.hpp"
#include "sim/scene.hpp"

namespace fieldslam::sim {

Scene BuildFieldScene(const SimOptions& options, const core::LocalEnuFrame& /*enu*/) {
  const FieldOptions& o = options.field;
  const auto seed = static_cast<std::uint64_t>(options.seed);
  const double width = (o.rows - 1) * o.row_spacing_m;
  const double x0 = -o.margin_m, y0 = -o.margin_m;
  const double res = o.grid_resolution_m;
  const int nx = static_cast<int>(std::ceil((o.row_length_m + 2 * o.margin_m) / res)) + 1;
  const int ny = static_cast<int>(std::ceil((width + 2 * o.margin_m) / res)) + 1;
  if (static_cast<double>(nx) * ny > 4.0e8) {
    core::ErrorLocation loc;
    loc.key = "sim.field.grid_resolution_m";
    throw core::Error(core::ErrorKind::kConfig, loc, "the heightfield would exceed 4e8 cells");
  }
  auto world = std::make_shared<World>(x0, y0, res, nx, ny);
  const std::uint64_t s1 = StreamSeed(seed, 701), s2 = StreamSeed(seed, 702);
  auto soil = [&](double x, double y) {
    return 0.02 * FractalNoise2(x, y, 6.0, 2, s1) +
           o.soil_roughness_m * FractalNoise2(x, y, 0.15, 3, s2);
  };
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      world->SetNode(ix, iy, static_cast<float>(soil(world->X(ix), world->Y(iy))), kClassGround);
    }
  }
  Rng rng(StreamSeed(seed, 703));
  std::string plants = "id,type,row,x_m,y_m,z_base_m,height_m,radius_m\n";
  int id = 0;
  auto add = [&](std::uint8_t cls, int row, double x, double y, double h, double r) {
    Primitive p;
    p.cls = cls;
    const double z = soil(x, y);
    p.center = Eigen::Vector3d(x, y, z + 0.5 * h);
    p.radii = Eigen::Vector3d(r, r, 0.5 * h);
    world->AddPrimitive(p);
    plants += std::to_string(id++) + "," + (cls == kClassCrop ? "crop" : "weed") + "," +
              std::to_string(row) + "," + Fixed(x, 4) + "," + Fixed(y, 4) + "," + Fixed(z, 4) +
              "," + Fixed(h, 4) + "," + Fixed(r, 4) + "\n";
  };
  for (int row = 0; row < o.rows; ++row) {
    for (double s = 0.5 * o.plant_spacing_m; s <= o.row_length_m; s += o.plant_spacing_m) {
      const double h = std::max(0.03, rng.Normal(o.plant_height_m, o.plant_height_std_m));
      const double r = std::max(0.01, o.plant_radius_m * rng.Uniform(0.7, 1.3));
      const double jx = rng.Normal(0.0, o.plant_jitter_m), jy = rng.Normal(0.0, o.plant_jitter_m);
      add(kClassCrop, row, s + jx, row * o.row_spacing_m + jy, h, r);
    }
  }
  const int n_weeds =
      static_cast<int>(std::lround(o.weeds_per_m2 * o.row_length_m * (width + o.row_spacing_m)));
  for (int k = 0; k < n_weeds; ++k) {
    const double x = rng.Uniform(0.0, o.row_length_m);
    const double y = rng.Uniform(-0.5 * o.row_spacing_m, width + 0.5 * o.row_spacing_m);
    add(kClassWeed, -1, x, y, rng.Uniform(0.03, 0.12), rng.Uniform(0.02, 0.07));
  }
  world->Finalize();
  Scene scene;
  scene.world = world;
  const auto& tr = options.trajectory;
  const std::string type = tr.type == "auto" ? "gantry" : tr.type;
  const double budget = RouteBudget(options);
  if (type == "gantry" || type == "lawnmower") {
    const double m = std::min(o.scan_margin_m, o.margin_m);  // 0.0 - 0.0 stays +0.0: same bytes
    scene.route.points = LawnmowerRoute(0.0 - m, o.row_length_m + m, 0.0 - m, width + m,
                                        tr.height_m, tr.lane_spacing_m, budget);
    if (type == "gantry") {
      scene.route.attitude = AttitudeMode::kLevel;
      scene.route.fixed_yaw = true;
      scene.route.yaw_rad = 0.0;
    }
  } else if (type == "static") {
    scene.route.points = {Eigen::Vector3d(0.5 * o.row_length_m, 0.5 * width, tr.height_m)};
    scene.route.attitude = AttitudeMode::kLevel;
  } else {
    core::ErrorLocation loc;
    loc.key = "sim.trajectory.type";
    throw core::Error(core::ErrorKind::kConfig, loc,
                      "trajectory '" + type +
                          "' does not fit the field world (use gantry, "
                          "lawnmower or static)");
  }
  std::string soil_csv = "x_m,y_m,z_m\n";
  for (double y = y0; y <= y0 + (ny - 1) * res + 1e-9; y += 0.1) {
    for (double x = x0; x <= x0 + (nx - 1) * res + 1e-9; x += 0.1) {
      soil_csv += Fixed(x, 2) + "," + Fixed(y, 2) + "," + Fixed(soil(x, y), 4) + "\n";
    }
  }
  scene.layers.push_back({"plants.csv", plants});
  scene.layers.push_back({"soil.csv", soil_csv});
  return scene;
}

}  // namespace fieldslam::sim
