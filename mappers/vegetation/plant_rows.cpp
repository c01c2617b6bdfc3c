#include "mappers/vegetation/plant_rows.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "core/units.hpp"

namespace fieldslam::mappers::vegetation {

Eigen::Vector2d AlongAcross(const Eigen::Vector2d& xy, double direction_deg) {
  const double a = core::DegToRad(direction_deg);
  const Eigen::Vector2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  return {xy.dot(along), xy.dot(across)};
}

Eigen::Vector2d FromAlongAcross(const Eigen::Vector2d& along_across, double direction_deg) {
  const double a = core::DegToRad(direction_deg);
  const Eigen::Vector2d along(std::cos(a), std::sin(a)), across(-std::sin(a), std::cos(a));
  return along_across.x() * along + along_across.y() * across;
}

namespace {

// The densest bands of width 2 * half_width in the sorted across-row coordinates `u`: greedily
// by count, at least min_plants and min_spacing_m from the rows already taken.
std::vector<double> EstimateOffsets(std::vector<double> u, const PlantRowOptions& o) {
  std::sort(u.begin(), u.end());
  struct Band {
    int count;
    double mean;
  };
  std::vector<Band> bands;
  std::size_t lo = 0, hi = 0;
  double sum = 0.0;
  for (std::size_t i = 0; i < u.size(); ++i) {
    while (hi < u.size() && u[hi] <= u[i] + o.half_width_m) sum += u[hi++];
    while (u[lo] < u[i] - o.half_width_m) sum -= u[lo++];
    const int n = static_cast<int>(hi - lo);
    bands.push_back({n, sum / n});
  }
  std::stable_sort(bands.begin(), bands.end(),
                   [](const Band& a, const Band& b) { return a.count > b.count; });
  std::vector<double> offsets;
  for (const Band& b : bands) {
    if (b.count < o.min_plants) break;
    const bool far = std::all_of(offsets.begin(), offsets.end(),
                                 [&](double r) { return std::abs(r - b.mean) >= o.min_spacing_m; });
    if (far) offsets.push_back(b.mean);
  }
  std::sort(offsets.begin(), offsets.end());
  return offsets;
}

}  // namespace

std::vector<PlantRow> FindRows(const std::vector<Eigen::Vector2d>& xy,
                               const PlantRowOptions& options, std::vector<int>* row_of,
                               std::vector<double>* distance_m) {
  std::vector<Eigen::Vector2d> aa(xy.size());
  std::vector<double> u(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) {
    aa[i] = AlongAcross(xy[i], options.direction_deg);
    u[i] = aa[i].y();
  }
  const bool given = !options.offsets_m.empty();
  std::vector<double> offsets = given ? options.offsets_m : EstimateOffsets(u, options);
  std::sort(offsets.begin(), offsets.end());
  std::vector<PlantRow> rows(offsets.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    rows[r].offset_m = offsets[r];
    rows[r].estimated = !given;
    rows[r].start_m = std::numeric_limits<double>::infinity();
    rows[r].end_m = -std::numeric_limits<double>::infinity();
  }
  std::vector<int> assigned(xy.size(), -1);
  std::vector<double> dist(xy.size(), std::numeric_limits<double>::infinity());
  for (std::size_t i = 0; i < xy.size(); ++i) {
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const double d = std::abs(u[i] - rows[r].offset_m);
      if (d < dist[i]) {
        dist[i] = d;
        if (d <= options.half_width_m) assigned[i] = static_cast<int>(r);
      }
    }
    if (assigned[i] < 0) continue;
    PlantRow& row = rows[static_cast<std::size_t>(assigned[i])];
    row.start_m = std::min(row.start_m, aa[i].x());
    row.end_m = std::max(row.end_m, aa[i].x());
    ++row.crops;
  }
  // Drop rows without crops and renumber.
  std::vector<int> renumber(rows.size(), -1);
  std::vector<PlantRow> kept;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].crops == 0) continue;
    renumber[r] = static_cast<int>(kept.size());
    kept.push_back(rows[r]);
  }
  for (int& a : assigned) a = a < 0 ? -1 : renumber[static_cast<std::size_t>(a)];
  if (row_of) *row_of = std::move(assigned);
  if (distance_m) *distance_m = std::move(dist);
  return kept;
}

}  // namespace fieldslam::mappers::vegetation
