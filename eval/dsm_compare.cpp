#include "eval/dsm_compare.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <utility>

#include "core/error.hpp"
#include "io/raster_io.hpp"

namespace fieldslam::eval {
namespace {

/// RMSE, bias and Pearson r of the samples (b - a).
ProfileComparison Stats(const std::string& name, const std::vector<double>& a,
                        const std::vector<double>& b) {
  if (a.size() < 2)
    throw core::Error(core::ErrorKind::kInput, {},
                      name + ": fewer than 2 samples where both rasters have data");
  ProfileComparison c;
  c.name = name;
  c.samples = a.size();
  const double n = static_cast<double>(a.size());
  double ma = 0, mb = 0, sse = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ma += a[i];
    mb += b[i];
    sse += (b[i] - a[i]) * (b[i] - a[i]);
  }
  ma /= n;
  mb /= n;
  c.rmse_m = std::sqrt(sse / n);
  c.bias_m = mb - ma;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  if (saa > 0.0 && sbb > 0.0) c.pearson = sab / std::sqrt(saa * sbb);
  return c;
}

Eigen::Vector2d Centre(const ElevationRaster& r, std::size_t row, std::size_t col) {
  return {r.x0 + (static_cast<double>(col) + 0.5) * r.cell_m,
          r.y0 - (static_cast<double>(row) + 0.5) * r.cell_m};
}

}  // namespace

ElevationRaster ReadElevationRaster(const std::string& path) {
  io::GeoRaster file = io::ReadRaster(path);
  ElevationRaster r;
  r.cols = static_cast<std::size_t>(file.grid.cols);
  r.rows = static_cast<std::size_t>(file.grid.rows);
  r.x0 = file.grid.min_x;
  r.y0 = file.grid.max_y;
  r.cell_m = file.grid.cell_m;
  r.z = std::move(file.grid.values);
  return r;
}

BandComparison CompareOnGrid(const ElevationRaster& a, const ElevationRaster& b) {
  BandComparison out;
  for (std::size_t row = 0; row < a.rows; ++row)
    for (std::size_t col = 0; col < a.cols; ++col) {
      const float za = a.z[row * a.cols + col];
      if (std::isnan(za)) continue;
      const Eigen::Vector2d c = Centre(a, row, col);
      const auto zb = b.Sample(c.x(), c.y());
      if (!zb) continue;
      out.a_m.push_back(za);
      out.b_m.push_back(*zb);
    }
  out.stats = Stats("overall (B on A's grid)", out.a_m, out.b_m);
  return out;
}

std::vector<BandComparison> CompareAlongBands(const ElevationRaster& a, const ElevationRaster& b,
                                              const std::vector<Profile>& profiles,
                                              double width_m) {
  if (!(width_m > 0.0)) core::ThrowInvalidArgument("profile width must be > 0 m");
  std::vector<BandComparison> out;
  for (const Profile& p : profiles) {
    if (p.vertices.size() < 2) core::ThrowInvalidArgument("profile '" + p.name + "': 2+ vertices");
    std::vector<std::pair<double, std::pair<double, double>>> samples;  // distance, (a, b)
    for (std::size_t row = 0; row < a.rows; ++row)
      for (std::size_t col = 0; col < a.cols; ++col) {
        const float za = a.z[row * a.cols + col];
        if (std::isnan(za)) continue;
        const Eigen::Vector2d c = Centre(a, row, col);
        double best = width_m, along = 0.0, start = 0.0;
        for (std::size_t k = 0; k + 1 < p.vertices.size(); ++k) {
          const Eigen::Vector2d d = p.vertices[k + 1] - p.vertices[k];
          const double len = d.norm();
          const double t =
              len > 0 ? std::clamp((c - p.vertices[k]).dot(d) / (len * len), 0.0, 1.0) : 0.0;
          const double dist = (p.vertices[k] + t * d - c).norm();
          if (dist < best) best = dist, along = start + t * len;
          start += len;
        }
        if (best > width_m / 2) continue;
        const auto zb = b.Sample(c.x(), c.y());
        if (zb) samples.push_back({along, {za, *zb}});
      }
    std::sort(samples.begin(), samples.end());
    BandComparison band;
    for (const auto& [d, ab] : samples) {
      band.distance_m.push_back(d);
      band.a_m.push_back(ab.first);
      band.b_m.push_back(ab.second);
    }
    band.stats = Stats("profile '" + p.name + "'", band.a_m, band.b_m);
    band.stats.name = p.name;
    out.push_back(std::move(band));
  }
  return out;
}

std::string ProfilePlotSvg(const std::vector<BandComparison>& bands) {
  const int w = 800, h = 220;
  std::ostringstream s;
  s << "<svg xmlns='http://www.w3.org/2000/svg' width='" << w << "' height='"
    << h * static_cast<int>(bands.size()) << "' font-family='sans-serif' font-size='12'>\n";
  for (std::size_t k = 0; k < bands.size(); ++k) {
    const BandComparison& b = bands[k];
    const int top = h * static_cast<int>(k);
    double d1 = b.distance_m.empty() ? 1.0 : std::max(1e-9, b.distance_m.back());
    double lo = 1e300, hi = -1e300;
    for (std::size_t i = 0; i < b.a_m.size(); ++i)
      lo = std::min({lo, b.a_m[i], b.b_m[i]}), hi = std::max({hi, b.a_m[i], b.b_m[i]});
    if (!(hi > lo)) hi = lo + 1.0;
    const auto px = [&](double d) { return 60.0 + (w - 80.0) * d / d1; };
    const auto py = [&](double z) { return top + 30.0 + (h - 60.0) * (hi - z) / (hi - lo); };
    s << "<text x='60' y='" << top + 18 << "'>" << b.stats.name << ": RMSE " << b.stats.rmse_m
      << " m, bias " << b.stats.bias_m << " m (A black, B red; " << lo << " .. " << hi << " m over "
      << d1 << " m)</text>\n";
    for (int series = 0; series < 2; ++series) {
      s << "<polyline fill='none' stroke='" << (series == 0 ? "black" : "red") << "' points='";
      const auto& z = series == 0 ? b.a_m : b.b_m;
      for (std::size_t i = 0; i < z.size(); ++i) s << px(b.distance_m[i]) << ',' << py(z[i]) << ' ';
      s << "'/>\n";
    }
  }
  s << "</svg>\n";
  return s.str();
}

}  // namespace fieldslam::eval
