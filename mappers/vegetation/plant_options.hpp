#pragma once
/// Options of the plant stage of the vegetation layer (`vegetation.plants:` section): the
/// selective-spraying paper's plant detection on points from a gantry or a low pass (grid
/// filter, RANSAC ground plane, radius outlier removal, Euclidean clustering; its parameter
/// values are the defaults), crop rows, spray targets and the liquid saving, and the sonar's
/// cone model that turns range readings into points.

#include <string>
#include <vector>

#include "core/config.hpp"

namespace fieldslam::mappers::vegetation {

/// Crop rows: straight lines along `direction_deg`; a plant within `half_width_m` of a row's
/// line is a crop, any other a weed.
struct PlantRowOptions {
  double direction_deg = 0.0;     ///< Row direction, deg counter-clockwise from +x (east).
  std::vector<double> offsets_m;  ///< Row lines' offsets across the rows, m (empty: estimated).
  double half_width_m = 0.05;     ///< Plants this close to a row line are crops, m.
  int min_plants = 4;             ///< An estimated row holds at least this many plants.
  double min_spacing_m = 0.25;    ///< Estimated rows are at least this far apart, m.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("direction_deg", direction_deg,
            Spec("deg",
                 "row direction, counter-clockwise from +x (east); the spray pass runs "
                 "along it")
                .Range(-360, 360));
    v.Field("offsets_m", offsets_m,
            Spec("m",
                 "offsets of the row lines across the rows (the coordinate along +90 deg from "
                 "direction_deg); empty: estimated from the plants' positions"));
    v.Field("half_width_m", half_width_m,
            Spec("m", "a plant within this of a row line is a crop, any other a weed")
                .Range(0.001, 10));
    v.Field("min_plants", min_plants,
            Spec("plants", "an estimated row holds at least this many plants").Range(1, 100000));
    v.Field("min_spacing_m", min_spacing_m,
            Spec("m", "estimated rows are at least this far apart").Range(0.01, 100));
  }
};

/// Spray targets and the spray plan: one valve per row on a boom that runs along the rows.
struct PlantSprayOptions {
  std::string target = "crop";  ///< Which plants are sprayed: crop, weed or all.
  /// Valve's static offset added to a plant's position (x, y along and across the rows), m.
  std::vector<double> valve_offset_m = {0.03, 0.04};
  double footprint_m = 0.05;  ///< Length of row a nozzle wets around a target, m.
  double speed_mps = 0.25;    ///< Speed of the spray pass along the rows, m/s.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("target", target,
            Spec("", "plants sprayed (crop: fertilizer or treatment on the crop; weed: herbicide)")
                .Choices({"crop", "weed", "all"}));
    v.Field("valve_offset_m", valve_offset_m,
            Spec("m",
                 "the valve's static offset [along, across] the rows added to a plant's "
                 "position to give its spray target (the paper: 3 cm, 4 cm)"));
    v.Field("footprint_m", footprint_m,
            Spec("m",
                 "length of row one nozzle wets around a target; liquid is compared with "
                 "continuous spraying of the same nozzle along the rows")
                .Range(0.001, 10));
    v.Field("speed_mps", speed_mps,
            Spec("m/s", "speed of the spray pass along the rows (times of spray_plan.csv)")
                .Range(0.001, 100));
  }
};

/// The sonar's cone model: each reading is the nearest return inside its cone, so the echo lies
/// on the spherical cap at the range; the cap is sampled and a sample inside the free space of
/// another reading (closer to that sensor than its range, inside its cone) is carved away.
struct PlantSonarOptions {
  int cap_rings = 3;                ///< Rings of cap samples (1 + 6 + 12 + ... samples).
  bool carve = true;                ///< Carve cap samples by the other readings' free space.
  double carve_tolerance_m = 0.01;  ///< A sample must be this much inside free space, m.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("cap_rings", cap_rings,
            Spec("", "rings of samples on a reading's spherical cap (0: the beam axis only)")
                .Range(0, 20));
    v.Field("carve", carve,
            Spec("", "remove cap samples inside another reading's free space (arc carving)"));
    v.Field("carve_tolerance_m", carve_tolerance_m,
            Spec("m",
                 "a cap sample is carved when this much nearer than another reading's "
                 "range inside its cone")
                .Range(0.0, 1));
  }
};

/// The `vegetation.plants:` section.
struct PlantOptions {
  bool enabled = false;               ///< `--mode auto` runs the plant stage (also with sonar0).
  double grid_m = 0.02;               ///< Voxel grid edge: one point per cell, m.
  int ransac_iterations = 1000;       ///< RANSAC iterations of the ground plane.
  double ransac_threshold_m = 0.045;  ///< Ground: within this of the plane, m.
  double max_ground_tilt_deg = 25.0;  ///< The ground plane's normal is this close to +z, deg.
  double min_ground_fraction = 0.2;   ///< Fewer plane inliers than this: no ground.
  double outlier_radius_m = 0.08;     ///< Radius of the outlier filter, m.
  int outlier_min_neighbours = 4;     ///< Fewer neighbours in the radius: noise.
  double cluster_gap_m = 0.04;        ///< Euclidean clustering distance, m.
  int min_cluster_points = 3;         ///< Smaller clusters are noise.
  double split_persistence_m = 0.02;  ///< Height peaks this prominent split a cluster, m.
  double split_fraction = 0.1;        ///< ... or this fraction of the peak's height.
  double split_jump_m = 0.04;         ///< A jump of the top surface this high splits, m.
  double max_plant_width_m = 0.6;     ///< A wider cluster (x-y extent) is not a plant, m.
  PlantRowOptions rows;               ///< Crop rows.
  PlantSprayOptions spray;            ///< Spray targets and plan.
  PlantSonarOptions sonar;            ///< Sonar ranges to points.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("enabled", enabled,
            Spec("", "run the plant stage in --mode auto (also on when the input has sonar0)"));
    v.Field("grid_m", grid_m,
            Spec("m", "voxel grid edge of the first filter: one point (centroid) per cell")
                .Range(0.001, 10));
    v.Field("ransac_iterations", ransac_iterations,
            Spec("", "RANSAC iterations of the ground plane").Range(1, 1000000));
    v.Field("ransac_threshold_m", ransac_threshold_m,
            Spec("m", "points within this of the RANSAC plane (or below it) are ground")
                .Range(0.0001, 10));
    v.Field("max_ground_tilt_deg", max_ground_tilt_deg,
            Spec("deg", "the ground plane's normal is within this of +z").Range(0, 89));
    v.Field("min_ground_fraction", min_ground_fraction,
            Spec("", "a plane with fewer inliers (fraction of the gridded points) is no ground")
                .Range(0, 1));
    v.Field("outlier_radius_m", outlier_radius_m,
            Spec("m", "radius of the radius outlier filter").Range(0.001, 10));
    v.Field("outlier_min_neighbours", outlier_min_neighbours,
            Spec("points", "fewer neighbours within the radius: noise").Range(0, 10000));
    v.Field("cluster_gap_m", cluster_gap_m,
            Spec("m", "Euclidean clustering distance of plant points").Range(0.001, 10));
    v.Field("min_cluster_points", min_cluster_points,
            Spec("points", "smaller clusters are noise").Range(1, 1000000));
    v.Field("split_persistence_m", split_persistence_m,
            Spec("m",
                 "a cluster splits into plants at height peaks rising at least this above the "
                 "saddle to a higher peak (plant_split.hpp; not in the paper; 0: off)")
                .Range(0.0, 10));
    v.Field("split_fraction", split_fraction,
            Spec("",
                 "... or at least this fraction of the peak's own height, if less (a low "
                 "weed beside a tall crop)")
                .Range(0.0, 1));
    v.Field("split_jump_m", split_jump_m,
            Spec("m",
                 "a surface cut off from a cluster's summit by drops of its top of more than "
                 "this between neighbouring grid cells is a plant of its own when at least 3 "
                 "cells wide (a low weed under a tall crop's side; plant_split.hpp; not in the "
                 "paper; the clustering gap by default; 0: off)")
                .Range(0.0, 10));
    v.Field("max_plant_width_m", max_plant_width_m,
            Spec("m", "a cluster wider (x-y extent) than this is not a plant").Range(0.001, 100));
    v.Section("rows", rows, "crop rows: crop or weed by row membership");
    v.Section("spray", spray, "spray targets, spray plan and liquid saving");
    v.Section("sonar", sonar, "sonar ranges to points: 15 deg cone, nearest return");
  }
};

}  // namespace fieldslam::mappers::vegetation
