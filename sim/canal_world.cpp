// The canal world: a trapezoidal irrigation canal along a curved centerline (y = f(x)), with
// width and bank height varying along the chainage, bushes on the banks, floating objects and
// an optional dry stretch. Water surface at z = 0.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/units.hpp"
#include "sim/random.hpp"
#include "sim/scene.hpp"

namespace fieldslam::sim {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;

/// The canal's centerline and cross-section as functions of x and the chainage.
class CanalShape {
 public:
  CanalShape(const CanalOptions& o, std::uint64_t seed) : o_(o) {
    Rng rng(StreamSeed(seed, 101));
    for (double& p : phase_) p = rng.Uniform(0.0, kTwoPi);
    // Chainage table along x at 0.05 m.
    step_ = 0.05;
    double s = 0.0, x = 0.0;
    xs_.push_back(0.0);
    ss_.push_back(0.0);
    while (s < o.length_m + 60.0) {
      const double slope = Slope(x + 0.5 * step_);
      s += step_ * std::sqrt(1.0 + slope * slope);
      x += step_;
      xs_.push_back(x);
      ss_.push_back(s);
    }
  }
  double Yc(double x) const {
    const double a = o_.curve_amplitude_m, l = o_.curve_wavelength_m;
    return a * std::sin(kTwoPi * x / l + phase_[0]) +
           0.35 * a * std::sin(kTwoPi * x / (0.43 * l) + phase_[1]) - Yc0();
  }
  double Slope(double x) const {
    const double a = o_.curve_amplitude_m, l = o_.curve_wavelength_m;
    return a * kTwoPi / l * std::cos(kTwoPi * x / l + phase_[0]) +
           0.35 * a * kTwoPi / (0.43 * l) * std::cos(kTwoPi * x / (0.43 * l) + phase_[1]);
  }
  /// Chainage of x (negative before the start), m.
  double ChainageOfX(double x) const {
    if (x <= 0.0) return x * std::sqrt(1.0 + Slope(0.0) * Slope(0.0));
    const double g = x / step_;
    const auto i = static_cast<std::size_t>(g);
    if (i + 1 >= xs_.size()) return ss_.back() + (x - xs_.back());
    return ss_[i] + (ss_[i + 1] - ss_[i]) * (g - static_cast<double>(i));
  }
  double XOfChainage(double s) const {
    if (s <= 0.0) return s / std::sqrt(1.0 + Slope(0.0) * Slope(0.0));
    const auto it = std::lower_bound(ss_.begin(), ss_.end(), s);
    if (it == ss_.end()) return xs_.back() + (s - ss_.back());
    const auto i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(1, it - ss_.begin()));
    return xs_[i - 1] + (xs_[i] - xs_[i - 1]) * (s - ss_[i - 1]) / (ss_[i] - ss_[i - 1]);
  }
  double Width(double s) const {
    const double l = o_.variation_wavelength_m;
    return o_.width_m *
           (1.0 + o_.width_variation * (0.7 * std::sin(kTwoPi * s / l + phase_[2]) +
                                        0.3 * std::sin(kTwoPi * s / (0.37 * l) + phase_[3])));
  }
  double Height(double s) const {
    const double l = o_.variation_wavelength_m;
    return o_.bank_height_m *
           (1.0 + o_.height_variation * (0.7 * std::sin(kTwoPi * s / (1.3 * l) + phase_[4]) +
                                         0.3 * std::sin(kTwoPi * s / (0.29 * l) + phase_[5])));
  }
  bool Wet(double s) const {
    if (o_.dry_stretch_m.size() != 2) return true;
    return s < o_.dry_stretch_m[0] || s > o_.dry_stretch_m[1];
  }
  /// Centerline point and left normal at chainage s.
  Eigen::Vector2d Point(double s, Eigen::Vector2d* left) const {
    const double x = XOfChainage(s);
    const double th = std::atan(Slope(x));
    if (left) *left = Eigen::Vector2d(-std::sin(th), std::cos(th));
    return Eigen::Vector2d(x, Yc(x));
  }
  double XEnd() const { return XOfChainage(o_.length_m); }

 private:
  double Yc0() const {
    const double a = o_.curve_amplitude_m, l = o_.curve_wavelength_m;
    return a * std::sin(phase_[0]) + 0.35 * a * std::sin(kTwoPi * 0.0 / (0.43 * l) + phase_[1]);
  }
  const CanalOptions& o_;
  double phase_[6] = {};
  double step_ = 0.05;
  std::vector<double> xs_, ss_;
};

std::string Obstacle(int id, const char* type, double s, const Primitive& p) {
  return std::to_string(id) + "," + type + "," + Fixed(s, 3) + "," + Fixed(p.center.x(), 4) + "," +
         Fixed(p.center.y(), 4) + "," + Fixed(p.center.z(), 4) + "," + Fixed(2 * p.radii.x(), 4) +
         "," + Fixed(2 * p.radii.y(), 4) + "," + Fixed(2 * p.radii.z(), 4) + "\n";
}

}  // namespace

Scene BuildCanalScene(const SimOptions& options, const core::LocalEnuFrame& enu) {
  const CanalOptions& o = options.canal;
  const auto seed = static_cast<std::uint64_t>(options.seed);
  if (o.dry_stretch_m.size() != 0 && o.dry_stretch_m.size() != 2) {
    core::ErrorLocation loc;
    loc.key = "sim.canal.dry_stretch_m";
    throw core::Error(core::ErrorKind::kConfig, loc, "expected [] or [start, end] in metres");
  }
  CanalShape shape(o, seed);
  const double tan_b = std::tan(core::DegToRad(o.bank_slope_deg));
  const double half_max = 0.5 * o.width_m * (1 + o.width_variation);
  const double band =
      half_max + o.bank_height_m * (1 + o.height_variation) / tan_b + o.ground_width_m;
  const double margin = 15.0;
  const double x_lo = -margin, x_hi = shape.XEnd() + margin;
  double y_lo = 1e9, y_hi = -1e9;
  for (double x = x_lo; x <= x_hi; x += 1.0) {
    y_lo = std::min(y_lo, shape.Yc(x));
    y_hi = std::max(y_hi, shape.Yc(x));
  }
  y_lo -= band;
  y_hi += band;
  const double res = o.grid_resolution_m;
  const int nx = static_cast<int>(std::ceil((x_hi - x_lo) / res)) + 1;
  const int ny = static_cast<int>(std::ceil((y_hi - y_lo) / res)) + 1;
  if (static_cast<double>(nx) * ny > 4.0e8) {
    core::ErrorLocation loc;
    loc.key = "sim.canal.grid_resolution_m";
    throw core::Error(core::ErrorKind::kConfig, loc,
                      "the heightfield would exceed 4e8 cells; use a coarser resolution");
  }
  auto world = std::make_shared<World>(x_lo, y_lo, res, nx, ny);
  const std::uint64_t rough_seed = StreamSeed(seed, 102);
  for (int ix = 0; ix < nx; ++ix) {
    const double x = world->X(ix);
    const double yc = shape.Yc(x), cos_t = 1.0 / std::sqrt(1.0 + shape.Slope(x) * shape.Slope(x));
    const double s = shape.ChainageOfX(x);
    const double a = 0.5 * shape.Width(s), h = shape.Height(s);
    const bool wet = shape.Wet(s);
    for (int iy = 0; iy < ny; ++iy) {
      const double y = world->Y(iy);
      const double ad = std::abs((y - yc) * cos_t);
      double z = 0.0;
      std::uint8_t cls = kClassWater;
      if (ad <= a) {
        if (!wet) {
          z = std::max(-o.water_depth_m, -(a - ad) * tan_b);
          cls = z <= -o.water_depth_m + 1e-9 ? kClassCanalBed : kClassBank;
        }
      } else if (ad <= a + h / tan_b) {
        z = (ad - a) * tan_b + 0.3 * o.ground_roughness_m * FractalNoise2(x, y, 0.8, 2, rough_seed);
        cls = kClassBank;
      } else {
        z = h + o.ground_roughness_m * FractalNoise2(x, y, 1.5, 2, rough_seed);
        cls = kClassGround;
      }
      world->SetNode(ix, iy, static_cast<float>(z), cls);
    }
  }
  // Bushes and floating objects.
  Rng rng(StreamSeed(seed, 103));
  std::string obstacles = "id,type,chainage_m,x_m,y_m,z_m,size_x_m,size_y_m,size_z_m\n";
  int id = 0;
  const int n_bushes = static_cast<int>(std::lround(o.bushes_per_100m * o.length_m / 100.0));
  for (int k = 0; k < n_bushes; ++k) {
    const double s = rng.Uniform(5.0, o.length_m - 5.0);
    const double side = rng.Bernoulli(0.5) ? 1.0 : -1.0;
    const double d = 0.5 * shape.Width(s) + shape.Height(s) / tan_b + rng.Uniform(-0.8, 2.5);
    Eigen::Vector2d left;
    const Eigen::Vector2d c = shape.Point(s, &left) + side * d * left;
    Primitive p;
    p.cls = kClassBush;
    p.radii = Eigen::Vector3d(rng.Uniform(0.4, 1.1), rng.Uniform(0.4, 1.1), rng.Uniform(0.4, 1.0));
    p.center = Eigen::Vector3d(c.x(), c.y(), world->HeightAt(c.x(), c.y()) + 0.6 * p.radii.z());
    world->AddPrimitive(p);
    obstacles += Obstacle(id++, "bush", s, p);
  }
  const int n_float =
      static_cast<int>(std::lround(o.floating_objects_per_100m * o.length_m / 100.0));
  for (int k = 0; k < n_float; ++k) {
    const double s = rng.Uniform(10.0, o.length_m - 10.0);
    const double a = 0.5 * shape.Width(s) - 0.6;
    const double d = rng.Uniform(-a, a);
    Primitive p;
    p.cls = kClassFloating;
    p.radii =
        Eigen::Vector3d(rng.Uniform(0.15, 0.45), rng.Uniform(0.15, 0.45), rng.Uniform(0.1, 0.25));
    if (!shape.Wet(s)) continue;
    Eigen::Vector2d left;
    const Eigen::Vector2d c = shape.Point(s, &left) + d * left;
    p.center = Eigen::Vector3d(c.x(), c.y(), 0.0);
    world->AddPrimitive(p);
    obstacles += Obstacle(id++, "floating", s, p);
  }
  world->Finalize();

  Scene scene;
  scene.world = world;
  // Route.
  const auto& tr = options.trajectory;
  std::string type = tr.type == "auto" ? "canal_follow" : tr.type;
  const double budget = RouteBudget(options);
  const double z = tr.height_m;  // above the water (z = 0)
  if (type == "canal_follow") {
    const double s0 = 5.0, r = 1.0;
    auto at = [&](double s, double off) {
      Eigen::Vector2d left;
      const Eigen::Vector2d p = shape.Point(s, &left) + off * left;
      return Eigen::Vector3d(p.x(), p.y(), z);
    };
    if (tr.return_to_start) {
      const double out = std::clamp(0.5 * (budget - M_PI * r), 1.0, o.length_m - 2 * s0);
      for (double s = s0; s < s0 + out; s += 0.5)
        scene.route.points.push_back(at(s, tr.lateral_offset_m - r));
      for (int k = 0; k <= 12; ++k) {
        const double phi = M_PI * k / 12.0;
        scene.route.points.push_back(
            at(s0 + out + r * std::sin(phi), tr.lateral_offset_m - r * std::cos(phi)));
      }
      for (double s = s0 + out; s >= s0; s -= 0.5)
        scene.route.points.push_back(at(s, tr.lateral_offset_m + r));
    } else {
      const double out = std::clamp(budget, 1.0, o.length_m - 2 * s0);
      for (double s = s0; s <= s0 + out; s += 0.5)
        scene.route.points.push_back(at(s, tr.lateral_offset_m));
    }
  } else if (type == "lawnmower") {
    scene.route.points =
        LawnmowerRoute(0.0, shape.XEnd(), y_lo + o.ground_width_m, y_hi - o.ground_width_m,
                       o.bank_height_m + tr.height_m, tr.lane_spacing_m, budget);
  } else if (type == "static") {
    scene.route.points = {
        Eigen::Vector3d(shape.Point(5.0, nullptr).x(), shape.Point(5.0, nullptr).y(), z)};
  } else {
    core::ErrorLocation loc;
    loc.key = "sim.trajectory.type";
    throw core::Error(core::ErrorKind::kConfig, loc,
                      "trajectory '" + type +
                          "' does not fit the canal world (use canal_follow, "
                          "lawnmower or static)");
  }

  // Ground truth layers.
  std::string profile = "chainage_m,x_m,y_m,heading_rad,width_m,bank_height_m,water_level_m,wet\n";
  for (double s = 0.0; s <= o.length_m + 1e-9; s += 1.0) {
    Eigen::Vector2d left;
    const Eigen::Vector2d p = shape.Point(s, &left);
    profile += Fixed(s, 1) + "," + Fixed(p.x(), 4) + "," + Fixed(p.y(), 4) + "," +
               Fixed(std::atan2(-left.x(), left.y()), 6) + "," + Fixed(shape.Width(s), 4) + "," +
               Fixed(shape.Height(s), 4) + ",0.0000," + (shape.Wet(s) ? "1" : "0") + "\n";
  }
  // Water polygons (one per wet stretch), WGS84 lon/lat per RFC 7946.
  std::vector<std::pair<double, double>> stretches;
  if (o.dry_stretch_m.size() == 2) {
    if (o.dry_stretch_m[0] > 0.0)
      stretches.push_back({0.0, std::min(o.dry_stretch_m[0], o.length_m)});
    if (o.dry_stretch_m[1] < o.length_m)
      stretches.push_back({std::max(0.0, o.dry_stretch_m[1]), o.length_m});
  } else {
    stretches.push_back({0.0, o.length_m});
  }
  auto lonlat = [&](const Eigen::Vector2d& p) {
    const core::Geodetic g = enu.ToGeodetic(Eigen::Vector3d(p.x(), p.y(), 0.0));
    return "[" + Fixed(g.longitude_deg, 9) + "," + Fixed(g.latitude_deg, 9) + "]";
  };
  std::string polys;
  for (const auto& [a, b] : stretches) {
    std::vector<Eigen::Vector2d> left_edge, right_edge;
    for (double s = a;; s = std::min(b, s + 1.0)) {
      Eigen::Vector2d n;
      const Eigen::Vector2d c = shape.Point(s, &n);
      left_edge.push_back(c + 0.5 * shape.Width(s) * n);
      right_edge.push_back(c - 0.5 * shape.Width(s) * n);
      if (s >= b) break;
    }
    std::string ring;
    for (const auto& p : right_edge) ring += (ring.empty() ? "" : ",") + lonlat(p);
    for (auto it = left_edge.rbegin(); it != left_edge.rend(); ++it) ring += "," + lonlat(*it);
    ring += "," + lonlat(right_edge.front());
    polys += std::string(polys.empty() ? "" : ",") + "[[" + ring + "]]";
  }
  std::ostringstream geo;
  geo << "{\"type\":\"FeatureCollection\",\"features\":[{\"type\":\"Feature\",\"properties\":"
      << "{\"layer\":\"water\",\"water_level_m\":0.0,\"enu_origin\":["
      << Fixed(enu.origin().latitude_deg, 9) << "," << Fixed(enu.origin().longitude_deg, 9) << ","
      << Fixed(enu.origin().altitude_m, 3) << "]},\"geometry\":{\"type\":\"MultiPolygon\","
      << "\"coordinates\":[" << polys << "]}}]}\n";
  scene.layers.push_back({"canal_profile.csv", profile});
  scene.layers.push_back({"obstacles.csv", obstacles});
  scene.layers.push_back({"water_polygon.geojson", geo.str()});
  return scene;
}

}  // namespace fieldslam::sim
