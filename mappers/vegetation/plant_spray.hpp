#pragma once
/// Spray targets, the spray plan and the liquid saving of selective spraying. A boom runs
/// along the rows at PlantSprayOptions::speed_mps with one valve per row (valve = row index);
/// a valve is open while its nozzle's footprint (footprint_m of row) covers a target, so each
/// target wets [along - footprint/2, along + footprint/2] and overlapping stretches merge.
/// Continuous spraying wets each row from its first to its last crop, plus half a footprint
/// at both ends. Liquid saving = 1 - wetted length / continuous length (same nozzle, same
/// flow: the liquid is proportional to the wetted length).

#include <Eigen/Core>
#include <vector>

#include "mappers/vegetation/plant_options.hpp"
#include "mappers/vegetation/plant_rows.hpp"

namespace fieldslam::mappers::vegetation {

/// One point to spray.
struct SprayTarget {
  int row = -1;                                  ///< Row (valve) it belongs to.
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  ///< Target position (plant + valve offset), m.
};

/// One valve switching.
struct SprayEvent {
  double time_s = 0.0;   ///< From the start of the spray pass, s.
  int valve = 0;         ///< Valve (= row index).
  bool on = false;       ///< Opens (true) or closes.
  double along_m = 0.0;  ///< Along-row position of the nozzle at the switch, m.
};

/// The spray plan and its liquid figures.
struct SprayPlan {
  std::vector<SprayEvent> events;    ///< By time, then valve.
  double sprayed_length_m = 0.0;     ///< Row length wetted by selective spraying, m.
  double continuous_length_m = 0.0;  ///< Row length wetted by continuous spraying, m.
  double pass_start_m = 0.0;  ///< Along-row position of the nozzles at time 0 (first opening), m.
  /// 100 * (1 - sprayed / continuous), %; NaN without rows.
  double liquid_saving_percent = 0.0;
};

/// The target of a plant at `xy`: xy + the valve offset (along, across the rows).
Eigen::Vector2d SprayTargetOf(const Eigen::Vector2d& xy, const PlantSprayOptions& spray,
                              double direction_deg);

/// Plans the pass over `rows` for `targets` (targets of row -1 or of no listed row are not
/// sprayed: they lie off the boom's nozzles).
SprayPlan PlanSpray(const std::vector<PlantRow>& rows, const std::vector<SprayTarget>& targets,
                    const PlantSprayOptions& spray, double direction_deg);

}  // namespace fieldslam::mappers::vegetation
