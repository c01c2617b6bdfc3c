#include "mappers/terrain/terrain_grid.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

namespace fieldslam::mappers::terrain {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;

bool Selected(const PointSelect& select, std::size_t i) { return select.empty() || select[i]; }

/// Sums of a plane fit in coordinates relative to the grid's north-west corner.
struct Moments {
  double n = 0, x = 0, y = 0, z = 0, xx = 0, xy = 0, yy = 0, xz = 0, yz = 0, zz = 0;
  void Add(double px, double py, double pz) {
    n += 1;
    x += px;
    y += py;
    z += pz;
    xx += px * px;
    xy += px * py;
    yy += py * py;
    xz += px * pz;
    yz += py * pz;
    zz += pz * pz;
  }
  void Add(const Moments& o) {
    n += o.n;
    x += o.x;
    y += o.y;
    z += o.z;
    xx += o.xx;
    xy += o.xy;
    yy += o.yy;
    xz += o.xz;
    yz += o.yz;
    zz += o.zz;
  }
};

/// Slope (deg) and residual std (m) of the least-squares plane; false when degenerate.
bool FitPlane(const Moments& m, double* slope_deg, double* rough_m) {
  const double mx = m.x / m.n, my = m.y / m.n, mz = m.z / m.n;
  const double cxx = m.xx / m.n - mx * mx, cxy = m.xy / m.n - mx * my;
  const double cyy = m.yy / m.n - my * my, cxz = m.xz / m.n - mx * mz;
  const double cyz = m.yz / m.n - my * mz, czz = m.zz / m.n - mz * mz;
  const double det = cxx * cyy - cxy * cxy;
  if (!(det > 1e-12 * std::max(1e-12, (cxx + cyy) * (cxx + cyy)))) return false;
  const double b = (cyy * cxz - cxy * cyz) / det;
  const double c = (cxx * cyz - cxy * cxz) / det;
  *slope_deg = std::atan(std::hypot(b, c)) * 180.0 / kPi;
  *rough_m = std::sqrt(std::max(0.0, czz - b * cxz - c * cyz));
  return true;
}

/// Smooths the filled cells towards the harmonic interpolant of the measured ones (Gauss-Seidel
/// on the 8-neighbour Laplacian, measured cells fixed): the ring fill alone leaves streaks.
template <class Neighbours>
void Relax(io::GridRaster& r, const std::vector<std::uint8_t>& mask, const Neighbours& neighbours) {
  std::vector<std::size_t> filled;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) filled.push_back(i);
  for (int sweep = 0; sweep < 100 && !filled.empty(); ++sweep) {
    for (const std::size_t i : filled) {
      double sum = 0.0;
      int n = 0;
      neighbours(i, [&](std::size_t j) {
        if (!std::isnan(r.values[j])) sum += r.values[j], ++n;
      });
      if (n > 0) r.values[i] = static_cast<float>(sum / n);
    }
  }
}

}  // namespace

io::GridRaster MakeGrid(const Eigen::Vector2d& lo, const Eigen::Vector2d& hi, double cell_m) {
  io::GridRaster g;
  g.cell_m = cell_m;
  g.cols = std::max(1, static_cast<int>(std::floor((hi.x() - lo.x()) / cell_m)) + 1);
  g.rows = std::max(1, static_cast<int>(std::floor((hi.y() - lo.y()) / cell_m)) + 1);
  g.min_x = lo.x();
  g.max_y = lo.y() + g.rows * cell_m;
  g.values.assign(static_cast<std::size_t>(g.cols) * g.rows, kNaN);
  return g;
}

std::optional<std::size_t> CellOf(const io::GridRaster& g, double x, double y) {
  const double fc = std::floor((x - g.min_x) / g.cell_m);
  const double fr = std::floor((g.max_y - y) / g.cell_m);
  if (!(fc >= 0 && fr >= 0 && fc < g.cols && fr < g.rows)) return std::nullopt;
  return static_cast<std::size_t>(fr) * g.cols + static_cast<std::size_t>(fc);
}

Eigen::Vector2d CellCentre(const io::GridRaster& g, std::size_t index) {
  const double c = static_cast<double>(index % g.cols);
  const double r = static_cast<double>(index / g.cols);
  return {g.min_x + (c + 0.5) * g.cell_m, g.max_y - (r + 0.5) * g.cell_m};
}

float ValueAt(const io::GridRaster& g, double x, double y) {
  const auto cell = CellOf(g, x, y);
  return cell ? g.values[*cell] : kNaN;
}

io::GridRaster CellMean(const std::vector<Eigen::Vector3f>& points, const PointSelect& select,
                        io::GridRaster grid) {
  std::vector<double> sum(grid.values.size(), 0.0);
  std::vector<int> count(grid.values.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!Selected(select, i)) continue;
    const auto cell = CellOf(grid, points[i].x(), points[i].y());
    if (!cell) continue;
    sum[*cell] += points[i].z();
    ++count[*cell];
  }
  for (std::size_t c = 0; c < sum.size(); ++c)
    grid.values[c] = count[c] > 0 ? static_cast<float>(sum[c] / count[c]) : kNaN;
  return grid;
}

io::GridRaster CellMax(const std::vector<Eigen::Vector3f>& points, const PointSelect& select,
                       io::GridRaster grid) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!Selected(select, i)) continue;
    const auto cell = CellOf(grid, points[i].x(), points[i].y());
    if (!cell) continue;
    float& v = grid.values[*cell];
    if (std::isnan(v) || points[i].z() > v) v = points[i].z();
  }
  return grid;
}

std::vector<std::uint8_t> FillHoles(io::GridRaster& r, int max_cells) {
  std::vector<std::uint8_t> mask(r.values.size(), 0);
  std::vector<std::size_t> frontier;
  const auto neighbours = [&r](std::size_t i, auto&& fn) {
    const int c = static_cast<int>(i % r.cols), row = static_cast<int>(i / r.cols);
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        const int cc = c + dc, rr = row + dr;
        if ((dr || dc) && cc >= 0 && rr >= 0 && cc < r.cols && rr < r.rows)
          fn(static_cast<std::size_t>(rr) * r.cols + cc);
      }
  };
  for (std::size_t i = 0; i < r.values.size(); ++i) {
    if (!std::isnan(r.values[i])) continue;
    bool edge = false;
    neighbours(i, [&](std::size_t j) { edge = edge || !std::isnan(r.values[j]); });
    if (edge) frontier.push_back(i);
  }
  std::vector<std::uint8_t> queued(r.values.size(), 0);
  for (int ring = 0; ring < max_cells && !frontier.empty(); ++ring) {
    std::vector<std::pair<std::size_t, float>> fills;
    for (const std::size_t i : frontier) {
      double sum = 0.0;
      int n = 0;
      neighbours(i, [&](std::size_t j) {
        if (!std::isnan(r.values[j])) sum += r.values[j], ++n;
      });
      if (n > 0) fills.emplace_back(i, static_cast<float>(sum / n));
    }
    std::vector<std::size_t> next;
    for (const auto& [i, v] : fills) r.values[i] = v, mask[i] = 1;
    for (const auto& [i, v] : fills) {
      neighbours(i, [&](std::size_t j) {
        if (std::isnan(r.values[j]) && !queued[j]) queued[j] = 1, next.push_back(j);
      });
    }
    for (const std::size_t j : next) queued[j] = 0;
    frontier.swap(next);
  }
  Relax(r, mask, neighbours);
  return mask;
}

namespace {
// The height of cell (c, r), or `centre` outside the grid or where it has none (the 3 x 3
// stencils of slope and hillshade stay defined at edges and holes).
float NeighbourOr(const io::GridRaster& h, int c, int r, float centre) {
  if (c < 0 || r < 0 || c >= h.cols || r >= h.rows) return centre;
  const float v = h.values[static_cast<std::size_t>(r) * h.cols + c];
  return std::isnan(v) ? centre : v;
}
}  // namespace

io::GridRaster SlopeDegrees(const io::GridRaster& h) {
  io::GridRaster out = h;
  const auto at = [&h](int c, int r, float centre) { return NeighbourOr(h, c, r, centre); };
  for (int r = 0; r < h.rows; ++r) {
    for (int c = 0; c < h.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * h.cols + c;
      const float z = h.values[i];
      if (std::isnan(z)) continue;
      const double a = at(c - 1, r - 1, z), b = at(c, r - 1, z), cc = at(c + 1, r - 1, z);
      const double d = at(c - 1, r, z), f = at(c + 1, r, z);
      const double g = at(c - 1, r + 1, z), hh = at(c, r + 1, z), ii = at(c + 1, r + 1, z);
      const double dzdx = ((cc + 2 * f + ii) - (a + 2 * d + g)) / (8 * h.cell_m);
      const double dzdy = ((a + 2 * b + cc) - (g + 2 * hh + ii)) / (8 * h.cell_m);
      out.values[i] = static_cast<float>(std::atan(std::hypot(dzdx, dzdy)) * 180.0 / kPi);
    }
  }
  return out;
}

PlaneFitRasters FitLocalPlanes(const std::vector<Eigen::Vector3f>& points,
                               const PointSelect& select, const io::GridRaster& grid, int window,
                               int min_points) {
  std::vector<Moments> cells(grid.values.size());
  double z0 = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < points.size(); ++i)
    if (Selected(select, i)) z0 = std::min(z0, static_cast<double>(points[i].z()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!Selected(select, i)) continue;
    const auto cell = CellOf(grid, points[i].x(), points[i].y());
    if (cell)
      cells[*cell].Add(points[i].x() - grid.min_x, grid.max_y - points[i].y(), points[i].z() - z0);
  }
  PlaneFitRasters out{grid, grid, grid};
  for (int r = 0; r < grid.rows; ++r) {
    for (int c = 0; c < grid.cols; ++c) {
      Moments m;
      for (int rr = std::max(0, r - window); rr <= std::min(grid.rows - 1, r + window); ++rr)
        for (int cc = std::max(0, c - window); cc <= std::min(grid.cols - 1, c + window); ++cc)
          m.Add(cells[static_cast<std::size_t>(rr) * grid.cols + cc]);
      const std::size_t i = static_cast<std::size_t>(r) * grid.cols + c;
      out.count.values[i] = static_cast<float>(m.n);
      double slope = 0.0, rough = 0.0;
      if (m.n < std::max(3, min_points) || !FitPlane(m, &slope, &rough)) continue;
      out.slope_deg.values[i] = static_cast<float>(slope);
      out.roughness_m.values[i] = static_cast<float>(rough);
    }
  }
  return out;
}

io::GridRaster Hillshade(const io::GridRaster& h) {
  io::GridRaster out = h;
  const double zenith = (90.0 - 45.0) * kPi / 180.0;
  const double azimuth = (360.0 - 315.0 + 90.0) * kPi / 180.0;
  const auto at = [&h](int c, int r, float centre) { return NeighbourOr(h, c, r, centre); };
  for (int r = 0; r < h.rows; ++r) {
    for (int c = 0; c < h.cols; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * h.cols + c;
      const float z = h.values[i];
      if (std::isnan(z)) continue;
      const double dzdx = ((at(c + 1, r - 1, z) + 2 * at(c + 1, r, z) + at(c + 1, r + 1, z)) -
                           (at(c - 1, r - 1, z) + 2 * at(c - 1, r, z) + at(c - 1, r + 1, z))) /
                          (8 * h.cell_m);
      // ESRI's convention: dz/dy along the rows (south minus north).
      const double dzdy = ((at(c - 1, r + 1, z) + 2 * at(c, r + 1, z) + at(c + 1, r + 1, z)) -
                           (at(c - 1, r - 1, z) + 2 * at(c, r - 1, z) + at(c + 1, r - 1, z))) /
                          (8 * h.cell_m);
      const double slope = std::atan(std::hypot(dzdx, dzdy));
      const double aspect = std::atan2(dzdy, -dzdx);
      const double v = std::cos(zenith) * std::cos(slope) +
                       std::sin(zenith) * std::sin(slope) * std::cos(azimuth - aspect);
      out.values[i] = static_cast<float>(std::clamp(v, 0.0, 1.0));
    }
  }
  return out;
}

std::size_t FiniteCells(const io::GridRaster& raster) {
  return static_cast<std::size_t>(std::count_if(raster.values.begin(), raster.values.end(),
                                                [](float v) { return std::isfinite(v); }));
}

}  // namespace fieldslam::mappers::terrain
