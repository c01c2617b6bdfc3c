#include "mappers/vegetation/plant_spray.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace fieldslam::mappers::vegetation {

Eigen::Vector2d SprayTargetOf(const Eigen::Vector2d& xy, const PlantSprayOptions& spray,
                              double direction_deg) {
  Eigen::Vector2d offset = Eigen::Vector2d::Zero();
  if (spray.valve_offset_m.size() >= 2) {
    offset = Eigen::Vector2d(spray.valve_offset_m[0], spray.valve_offset_m[1]);
  }
  return xy + FromAlongAcross(offset, direction_deg);
}

namespace {

// Merged [start, end] stretches of the intervals `a +- half`.
std::vector<std::pair<double, double>> Merge(std::vector<double> along, double half) {
  std::sort(along.begin(), along.end());
  std::vector<std::pair<double, double>> out;
  for (double a : along) {
    if (!out.empty() && a - half <= out.back().second) {
      out.back().second = a + half;
    } else {
      out.emplace_back(a - half, a + half);
    }
  }
  return out;
}

}  // namespace

SprayPlan PlanSpray(const std::vector<PlantRow>& rows, const std::vector<SprayTarget>& targets,
                    const PlantSprayOptions& spray, double direction_deg) {
  SprayPlan plan;
  const double half = 0.5 * spray.footprint_m;
  std::vector<std::vector<double>> along(rows.size());
  for (const SprayTarget& t : targets) {
    if (t.row < 0 || static_cast<std::size_t>(t.row) >= rows.size()) continue;
    along[static_cast<std::size_t>(t.row)].push_back(AlongAcross(t.xy, direction_deg).x());
  }
  // Time 0: the first valve opens (or, with nothing to spray, the nozzles reach the rows).
  double first_row = std::numeric_limits<double>::infinity(), first_target = first_row;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    plan.continuous_length_m += rows[r].end_m - rows[r].start_m + spray.footprint_m;
    first_row = std::min(first_row, rows[r].start_m - half);
    for (double a : along[r]) first_target = std::min(first_target, a - half);
  }
  plan.pass_start_m = std::isfinite(first_target) ? first_target : first_row;
  if (rows.empty()) {
    plan.pass_start_m = 0.0;
    plan.liquid_saving_percent = std::numeric_limits<double>::quiet_NaN();
    return plan;
  }
  for (std::size_t r = 0; r < rows.size(); ++r) {
    for (const auto& [a, b] : Merge(along[r], half)) {
      plan.sprayed_length_m += b - a;
      const int valve = static_cast<int>(r);
      plan.events.push_back({(a - plan.pass_start_m) / spray.speed_mps, valve, true, a});
      plan.events.push_back({(b - plan.pass_start_m) / spray.speed_mps, valve, false, b});
    }
  }
  std::sort(plan.events.begin(), plan.events.end(), [](const SprayEvent& x, const SprayEvent& y) {
    return x.time_s != y.time_s ? x.time_s < y.time_s : x.valve < y.valve;
  });
  plan.liquid_saving_percent =
      plan.continuous_length_m > 0.0
          ? 100.0 * (1.0 - plan.sprayed_length_m / plan.continuous_length_m)
          : std::numeric_limits<double>::quiet_NaN();
  return plan;
}

}  // namespace fieldslam::mappers::vegetation
