#pragma once
/// Options of the terrain layer (`terrain:` section): statistical outlier removal, the Cloth
/// Simulation Filter (Zhang et al. 2016, "An Easy-to-Use Airborne LiDAR Data Filtering Method
/// Based on Cloth Simulation", Remote Sensing 8(6):501; its parameter names), the DEM/DSM grid,
/// and the two traversability methods of the fire-mitigation paper (point-ratio heuristic and
/// fuzzy slope/roughness system).

#include <string>
#include <vector>

#include "core/config.hpp"

namespace fieldslam::mappers::terrain {

/// Statistical outlier removal (PCL's StatisticalOutlierRemoval): a point whose mean distance
/// to its k nearest neighbours exceeds mean + std_mul * std of that distance over the cloud is
/// an outlier.
struct SorOptions {
  bool enabled = true;   ///< Run the filter.
  int k = 8;             ///< Neighbours per point.
  double std_mul = 3.0;  ///< Threshold in standard deviations.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("enabled", enabled, Spec("", "run statistical outlier removal"));
    v.Field("k", k, Spec("points", "neighbours of the mean neighbour distance").Range(1, 100));
    v.Field("std_mul", std_mul,
            Spec("", "outlier: mean neighbour distance > mean + std_mul * std").Range(0.0, 100));
  }
};

/// The Cloth Simulation Filter (paper section 2; names as in the paper and its library).
struct CsfOptions {
  double cloth_resolution = 0.5;     ///< Particle spacing of the cloth, m.
  int rigidness = 3;                 ///< 1 steep slopes, 2 terraces, 3 flat terrain.
  double time_step = 0.65;           ///< Time step of the Verlet integration.
  int iterations = 500;              ///< Maximum simulation steps.
  double class_threshold = 0.5;      ///< Points within this of the cloth are ground, m.
  bool slope_smooth = true;          ///< Slope post-processing of movable particles.
  double slope_smooth_height = 0.3;  ///< Post-processing pulls movable particles this close, m.
  double gravity = 0.2;              ///< Particle acceleration per unit time squared (library).
  double damping = 0.01;             ///< Velocity damping of the Verlet step.
  double stop_height_m = 0.005;      ///< Stop when no particle moved more than this, m.
  /// Reclassify once against the DEM of the first ground points (not in the paper): the cloth
  /// rests on the lowest returns, so the cloth's band cuts the upper half of the ground's noise.
  bool dem_refine = false;

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("cloth_resolution", cloth_resolution,
            Spec("m", "particle spacing of the cloth").Range(0.01, 100));
    v.Field("rigidness", rigidness,
            Spec("", "cloth rigidness: 1 steep slopes, 2 terraces, 3 flat terrain").Range(1, 3));
    v.Field("time_step", time_step, Spec("", "time step of the cloth simulation").Range(0.01, 2));
    v.Field("iterations", iterations, Spec("", "maximum cloth simulation steps").Range(1, 10000));
    v.Field(
        "class_threshold", class_threshold,
        Spec("m", "points within this distance of the settled cloth are ground").Range(0.001, 100));
    v.Field("slope_smooth", slope_smooth,
            Spec("", "slope post-processing: movable particles near steep ground snap to it"));
    v.Field("slope_smooth_height", slope_smooth_height,
            Spec("m", "movable particles within this of their ground height snap to it")
                .Range(0.0, 100));
    v.Field(
        "gravity", gravity,
        Spec("", "particle acceleration of the simulation (the library's 0.2)").Range(1e-3, 10));
    v.Field("damping", damping, Spec("", "velocity damping of the Verlet step").Range(0.0, 1.0));
    v.Field("stop_height_m", stop_height_m,
            Spec("m", "the simulation stops when no particle moved more than this").Min(0.0));
    v.Field("dem_refine", dem_refine,
            Spec("",
                 "reclassify once: ground = within class_threshold of the DEM of the cloth's "
                 "ground points (the cloth rests on the lowest returns; not in the paper)"));
  }
};

/// Neighbourhood vote after the cloth (not in the paper): a point's class is re-decided by the
/// classes of the points within `radius_m` (3-D, itself included), `passes` times. A ground point
/// whose neighbours are non-ground in a fraction >= `to_non_ground` becomes non-ground (the low
/// flanks of small plants, inside the cloth's band, touch the plant's upper points); a non-ground
/// point whose fraction is <= `to_ground` becomes ground (the upper noise tail of bare soil).
struct VoteOptions {
  double radius_m = 0.0;       ///< Neighbourhood radius, m; 0: no vote.
  double to_non_ground = 0.2;  ///< Ground -> non-ground at this non-ground fraction or more.
  double to_ground = 0.05;     ///< Non-ground -> ground at this non-ground fraction or less.
  int passes = 2;              ///< Vote passes (each on the previous pass's classes).

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("radius_m", radius_m,
            Spec("m", "3-D neighbourhood of the class vote after the cloth (0: no vote)")
                .Range(0.0, 10));
    v.Field("to_non_ground", to_non_ground,
            Spec("", "a ground point becomes non-ground when this fraction of its neighbours is")
                .Range(0.0, 1.0));
    v.Field("to_ground", to_ground,
            Spec("",
                 "a non-ground point becomes ground when at most this fraction of its "
                 "neighbours is non-ground")
                .Range(0.0, 1.0));
    v.Field("passes", passes, Spec("", "vote passes, each on the previous classes").Range(1, 10));
  }
};

/// Gauss2mf parameters of one fuzzy set: 1 on [mu1, mu2], a Gaussian of sigma1 below mu1 and
/// of sigma2 above mu2 (MATLAB's Gaussian-combination membership).
struct FuzzySet {
  double sigma1 = 1.0;  ///< Spread below mu1.
  double mu1 = 0.0;     ///< Start of the plateau.
  double sigma2 = 1.0;  ///< Spread above mu2.
  double mu2 = 0.0;     ///< End of the plateau.

  /// [sigma1, mu1, sigma2, mu2] for the config.
  std::vector<double> AsList() const { return {sigma1, mu1, sigma2, mu2}; }
};

/// Traversability (fire-mitigation paper): heuristic and fuzzy.
struct TraversabilityOptions {
  double heuristic_cell_m = 1.0;       ///< Cell of the point-ratio heuristic, m.
  double heuristic_max_ratio = 0.3;    ///< non-ground / ground above this: not traversable.
  double obstacle_max_height_m = 2.0;  ///< Non-ground points higher above the DEM are ignored, m.
  double fuzzy_cell_m = 0.3;           ///< Cell of the fuzzy method, m.
  int fuzzy_window_cells = 1;          ///< Plane fit over (2w+1)^2 cells.
  int fuzzy_min_points = 5;            ///< Fewer points in the window: no value.
  // Memberships [sigma1, mu1, sigma2, mu2]: roughness in m, slope in deg, output in [0, 1].
  std::vector<double> smooth = {0.01, 0.0, 0.02, 0.02};
  std::vector<double> rough = {0.02, 0.06, 0.02, 0.08};
  std::vector<double> rocky = {0.03, 0.14, 1.0, 10.0};
  std::vector<double> flat = {3.0, 0.0, 4.0, 6.0};
  std::vector<double> sloped = {4.0, 15.0, 4.0, 20.0};
  std::vector<double> steep = {5.0, 30.0, 10.0, 90.0};
  std::vector<double> low = {0.1, 0.0, 0.1, 0.15};
  std::vector<double> medium = {0.1, 0.45, 0.1, 0.55};
  std::vector<double> high = {0.1, 0.85, 0.1, 1.0};

  void Visit(core::ConfigVisitor& v);
};

/// Grids and outputs.
struct GridOptions {
  double gsd_m = 0.1;                ///< Ground sample distance of DEM, DSM, slope, roughness, m.
  double fill_max_distance_m = 5.0;  ///< Holes are filled up to this far from data, m.
  int roughness_window_cells = 1;    ///< Roughness plane fit over (2w+1)^2 cells.
  double mesh_cell_m = 0.5;          ///< Cell of the averaged ground points of the mesh, m.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field(
        "gsd_m", gsd_m,
        Spec("m", "ground sample distance of DEM, DSM, slope and roughness").Range(0.005, 1000));
    v.Field("fill_max_distance_m", fill_max_distance_m,
            Spec("m", "empty cells up to this far from a filled cell are interpolated").Min(0.0));
    v.Field(
        "roughness_window_cells", roughness_window_cells,
        Spec("cells", "roughness: plane fit over (2w+1)^2 cells of ground points").Range(0, 10));
    v.Field("mesh_cell_m", mesh_cell_m,
            Spec("m", "ground mesh: Delaunay over the mean ground point per cell of this size")
                .Range(0.01, 1000));
  }
};

/// The `terrain:` section.
struct TerrainOptions {
  SorOptions sor;
  CsfOptions csf;
  VoteOptions vote;
  GridOptions grid;
  TraversabilityOptions traversability;
  double keyframe_voxel_m = 0.05;  ///< Mapper: keyframe scans are voxel-downsampled to this, m.
  double max_range_m = 40.0;       ///< Mapper: returns farther from the body are dropped, m.
  bool write_ply = true;           ///< Write terrain_classified.ply.
  bool write_mesh = true;          ///< Write terrain_mesh.ply.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Section("sor", sor, "statistical outlier removal");
    v.Section("csf", csf, "Cloth Simulation Filter (Zhang et al. 2016)");
    v.Section("vote", vote, "neighbourhood class vote after the cloth (not in the paper)");
    v.Section("grid", grid, "DEM/DSM grid, hole filling, roughness window, mesh");
    v.Section("traversability", traversability,
              "heuristic and fuzzy traversability (fire-mitigation paper)");
    v.Field(
        "keyframe_voxel_m", keyframe_voxel_m,
        Spec("m", "mapper: each keyframe's scan is voxel-downsampled to this").Range(0.001, 10));
    v.Field("max_range_m", max_range_m,
            Spec("m",
                 "mapper: returns farther than this from the keyframe's body are dropped (sparse, "
                 "grazing; 0: keep all)")
                .Min(0.0));
    v.Field("write_ply", write_ply,
            Spec("", "write terrain_classified.ply (class 2 ground, 1 non-ground)"));
    v.Field("write_mesh", write_mesh, Spec("", "write terrain_mesh.ply (the ground mesh)"));
  }
};

/// A FuzzySet from [sigma1, mu1, sigma2, mu2]; throws kConfig naming `name` otherwise.
FuzzySet ToFuzzySet(const std::vector<double>& list, const std::string& name);

}  // namespace fieldslam::mappers::terrain
