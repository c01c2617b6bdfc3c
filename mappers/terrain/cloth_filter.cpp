#include "mappers/terrain/cloth_filter.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>

#include "core/error.hpp"

namespace fieldslam::mappers::terrain {
namespace {

/// The cloth during the simulation, in inverted heights h = -z.
struct ClothState {
  Cloth grid;             // geometry (z unused until the end)
  std::vector<double> h;  // current height
  std::vector<double> h_prev;
  std::vector<double> ihv;  // intersection height value (highest inverted point below)
  std::vector<std::uint8_t> movable;
  std::size_t Index(int c, int r) const { return static_cast<std::size_t>(r) * grid.cols + c; }
};

void CheckOptions(const CsfOptions& o) {
  if (!(o.cloth_resolution > 0.0) || !std::isfinite(o.cloth_resolution))
    core::ThrowInvalidArgument("csf.cloth_resolution must be > 0 m");
  if (o.rigidness < 1 || o.rigidness > 3)
    core::ThrowInvalidArgument("csf.rigidness must be 1, 2 or 3");
  if (!(o.time_step > 0.0) || o.iterations < 1)
    core::ThrowInvalidArgument("csf.time_step must be > 0 and csf.iterations >= 1");
}

/// Breadth-first flood over the 4-neighbours of the cloth grid from the cells in `queue`:
/// `visit(i, j)` is called for each neighbour j of a cell i taken from the queue and returns
/// true when j is to be visited in turn.
template <class Visit>
void Flood4(const ClothState& s, std::deque<std::size_t> queue, Visit visit) {
  constexpr int kDc[4] = {1, -1, 0, 0};
  constexpr int kDr[4] = {0, 0, 1, -1};
  while (!queue.empty()) {
    const std::size_t i = queue.front();
    queue.pop_front();
    const int c = static_cast<int>(i % s.grid.cols);
    const int r = static_cast<int>(i / s.grid.cols);
    for (int k = 0; k < 4; ++k) {
      const int cc = c + kDc[k];
      const int rr = r + kDr[k];
      if (cc < 0 || rr < 0 || cc >= s.grid.cols || rr >= s.grid.rows) continue;
      const std::size_t j = s.Index(cc, rr);
      if (visit(i, j)) queue.push_back(j);
    }
  }
}

/// Step 2: the grid over the points' x-y box (two particles of margin) and each particle's
/// IHV; empty particles take the IHV of the nearest filled one (breadth-first over the grid).
ClothState MakeCloth(const std::vector<Eigen::Vector3f>& points, const CsfOptions& o) {
  Eigen::Vector2d lo(std::numeric_limits<double>::max(), std::numeric_limits<double>::max());
  Eigen::Vector2d hi = -lo;
  double h_max = -std::numeric_limits<double>::max();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p.head<2>().cast<double>());
    hi = hi.cwiseMax(p.head<2>().cast<double>());
    h_max = std::max(h_max, -static_cast<double>(p.z()));
  }
  ClothState s;
  const double res = o.cloth_resolution;
  s.grid.spacing_m = res;
  s.grid.origin_x = lo.x() - 2 * res;
  s.grid.origin_y = lo.y() - 2 * res;
  s.grid.cols = static_cast<int>(std::ceil((hi.x() - lo.x()) / res)) + 5;
  s.grid.rows = static_cast<int>(std::ceil((hi.y() - lo.y()) / res)) + 5;
  const std::size_t n = static_cast<std::size_t>(s.grid.cols) * s.grid.rows;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.ihv.assign(n, nan);
  for (const auto& p : points) {
    const int c = static_cast<int>(std::lround((p.x() - s.grid.origin_x) / res));
    const int r = static_cast<int>(std::lround((p.y() - s.grid.origin_y) / res));
    double& v = s.ihv[s.Index(c, r)];
    const double h = -static_cast<double>(p.z());
    if (std::isnan(v) || h > v) v = h;
  }
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isnan(s.ihv[i])) queue.push_back(i);
  Flood4(s, std::move(queue), [&s](std::size_t i, std::size_t j) {
    if (!std::isnan(s.ihv[j])) return false;
    s.ihv[j] = s.ihv[i];
    return true;
  });
  s.h.assign(n, h_max + 0.05);
  s.h_prev = s.h;
  s.movable.assign(n, 1);
  return s;
}

/// Closes the height difference of one spring by the rigidness fractions of the library
/// (0.3 of the difference per repetition, `rigidness` repetitions).
inline void Spring(ClothState& s, std::size_t a, std::size_t b, double single, double both) {
  const bool ma = s.movable[a] != 0;
  const bool mb = s.movable[b] != 0;
  const double d = s.h[b] - s.h[a];
  if (ma && mb) {
    s.h[a] += d * both;
    s.h[b] -= d * both;
  } else if (ma) {
    s.h[a] += d * single;
  } else if (mb) {
    s.h[b] -= d * single;
  }
}

/// Step 3, one time step; returns the largest height change of a particle still movable.
double TimeStep(ClothState& s, const CsfOptions& o, double single, double both) {
  const double drop = o.gravity * o.time_step * o.time_step;
  const std::size_t n = s.h.size();
  std::vector<double> before = s.h;
  for (std::size_t i = 0; i < n; ++i) {
    if (!s.movable[i]) continue;
    const double next = s.h[i] + (s.h[i] - s.h_prev[i]) * (1.0 - o.damping) - drop;
    s.h_prev[i] = s.h[i];
    s.h[i] = next;
  }
  // Springs to the immediate neighbours (4 + diagonals) and the secondary ones two particles
  // away, as in the library's cloth (structural, shear and bending springs).
  static constexpr int kSprings[6][2] = {{1, 0}, {0, 1}, {1, 1}, {2, 0}, {0, 2}, {2, 2}};
  for (int r = 0; r < s.grid.rows; ++r) {
    for (int c = 0; c < s.grid.cols; ++c) {
      const std::size_t i = s.Index(c, r);
      for (const auto& d : kSprings) {
        if (c + d[0] < s.grid.cols && r + d[1] < s.grid.rows)
          Spring(s, i, s.Index(c + d[0], r + d[1]), single, both);
      }
      if (c >= 1 && r + 1 < s.grid.rows) Spring(s, i, s.Index(c - 1, r + 1), single, both);
      if (c >= 2 && r + 2 < s.grid.rows) Spring(s, i, s.Index(c - 2, r + 2), single, both);
    }
  }
  double max_move = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!s.movable[i]) continue;
    if (s.h[i] <= s.ihv[i]) {
      s.h[i] = s.ihv[i];
      s.h_prev[i] = s.ihv[i];
      s.movable[i] = 0;
    }
    max_move = std::max(max_move, std::abs(s.h[i] - before[i]));
  }
  return max_move;
}

/// Step 4: movable particles beside unmovable ones whose IHV lies within `height` of the
/// neighbour's settled height snap to their IHV, growing outward from the settled cloth.
std::size_t SlopeSmooth(ClothState& s, double height) {
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < s.h.size(); ++i)
    if (!s.movable[i]) queue.push_back(i);
  std::size_t moved = 0;
  Flood4(s, std::move(queue), [&](std::size_t i, std::size_t j) {
    if (!s.movable[j] || std::abs(s.ihv[j] - s.h[i]) >= height) return false;
    s.h[j] = s.ihv[j];
    s.movable[j] = 0;
    ++moved;
    return true;
  });
  return moved;
}

}  // namespace

double Cloth::HeightAt(double x, double y) const {
  const double fx = std::clamp((x - origin_x) / spacing_m, 0.0, cols - 1.0);
  const double fy = std::clamp((y - origin_y) / spacing_m, 0.0, rows - 1.0);
  const int c0 = std::min(static_cast<int>(fx), cols - 2 < 0 ? 0 : cols - 2);
  const int r0 = std::min(static_cast<int>(fy), rows - 2 < 0 ? 0 : rows - 2);
  const int c1 = std::min(c0 + 1, cols - 1);
  const int r1 = std::min(r0 + 1, rows - 1);
  const double tx = fx - c0;
  const double ty = fy - r0;
  const auto at = [this](int c, int r) { return z[static_cast<std::size_t>(r) * cols + c]; };
  return (1 - ty) * ((1 - tx) * at(c0, r0) + tx * at(c1, r0)) +
         ty * ((1 - tx) * at(c0, r1) + tx * at(c1, r1));
}

std::vector<std::uint8_t> ClassifyAgainstCloth(const std::vector<Eigen::Vector3f>& points,
                                               const Cloth& cloth, double class_threshold) {
  std::vector<std::uint8_t> ground(points.size(), 0);
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3f& p = points[i];
    ground[i] = std::abs(p.z() - cloth.HeightAt(p.x(), p.y())) < class_threshold ? 1 : 0;
  }
  return ground;
}

CsfResult ClothSimulationFilter(const std::vector<Eigen::Vector3f>& points,
                                const CsfOptions& options) {
  CheckOptions(options);
  CsfResult out;
  if (points.empty()) return out;
  ClothState s = MakeCloth(points, options);
  const double single = 1.0 - std::pow(0.7, options.rigidness);
  const double both = 0.5 * (1.0 - std::pow(0.4, options.rigidness));
  for (out.iterations = 1; out.iterations <= options.iterations; ++out.iterations) {
    const double moved = TimeStep(s, options, single, both);
    if (moved < options.stop_height_m) {
      out.converged = true;
      break;
    }
  }
  out.iterations = std::min(out.iterations, options.iterations);
  if (options.slope_smooth) out.smoothed_particles = SlopeSmooth(s, options.slope_smooth_height);
  out.cloth = s.grid;
  out.cloth.z.resize(s.h.size());
  for (std::size_t i = 0; i < s.h.size(); ++i) out.cloth.z[i] = -s.h[i];
  out.ground = ClassifyAgainstCloth(points, out.cloth, options.class_threshold);
  for (const std::uint8_t g : out.ground) out.ground_points += g;
  return out;
}

}  // namespace fieldslam::mappers::terrain
