#pragma once
/// A generated scene: the world, the route through it and its ground-truth layers.

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/geodesy.hpp"
#include "sim/sim_options.hpp"
#include "sim/trajectory.hpp"
#include "sim/world.hpp"

namespace fieldslam::sim {

/// One ground-truth file: its path below DIR/ground_truth and its content.
struct LayerFile {
  std::string relative_path;  ///< e.g. "canal_profile.csv".
  std::string content;        ///< The whole file.
};

/// Everything the sensors need from the world, plus what is written as ground truth.
struct Scene {
  std::shared_ptr<const World> world;  ///< The geometry all sensors ray-cast.
  Route route;                         ///< The path the trajectory follows.
  std::vector<LayerFile> layers;       ///< Ground-truth layers of the world.
};

/// Builds the scene of options.world ("canal", "forest", "field", "far_field") deterministically
/// from options.seed. Throws kConfig for inconsistent parameters.
Scene BuildScene(const SimOptions& options, const core::LocalEnuFrame& enu);

/// The canal world (sim/canal_world.cpp).
Scene BuildCanalScene(const SimOptions& options, const core::LocalEnuFrame& enu);
/// The forest world (sim/forest_world.cpp).
Scene BuildForestScene(const SimOptions& options, const core::LocalEnuFrame& enu);
/// The crop-field world (sim/field_world.cpp).
Scene BuildFieldScene(const SimOptions& options, const core::LocalEnuFrame& enu);
/// The far-field world (sim/far_field_world.cpp).
Scene BuildFarFieldScene(const SimOptions& options, const core::LocalEnuFrame& enu);

/// A lawnmower (boustrophedon) route over [x0, x1] x [y0, y1] at height z, lanes along x,
/// `lane_spacing_m` apart, rounded turns, at most `budget_m` long, m.
std::vector<Eigen::Vector3d> LawnmowerRoute(double x0, double x1, double y0, double y1, double z,
                                            double lane_spacing_m, double budget_m);

/// Route length the platform can fly in the run: speed times duration minus the ramps, m.
double RouteBudget(const SimOptions& options);

/// The still start of the run: sim.trajectory.still_start_s, at most a quarter of duration_s, s.
double StillStart(const SimOptions& options);

/// CSV text of a number with fixed decimals (locale-independent).
std::string Fixed(double v, int decimals);

}  // namespace fieldslam::sim
