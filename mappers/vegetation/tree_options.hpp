#pragma once
/// Options of the tree stage of the vegetation layer (`vegetation.trees:` section): which points
/// are vegetation (height above the terrain's DEM), stem detection in a height slice, the
/// diameter at breast height by circle fit, stem-seeded region growing into tree instances, and
/// the Gaussian kernel density map of trees per hectare.

#include "core/config.hpp"

namespace fieldslam::mappers::vegetation {

/// Vegetation points: higher above the DEM than max(rmse_factor * ground-fit RMSE, min_m), or
/// than fixed_m when it is > 0 (the orchard paper: 3 x RMSE, about 0.4 m).
struct AboveGroundOptions {
  double rmse_factor = 3.0;  ///< Multiple of the ground mesh's RMSE.
  double min_m = 0.1;        ///< Lower bound of the threshold, m.
  double fixed_m = 0.0;      ///< A fixed threshold, m (> 0 replaces the rule).

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("rmse_factor", rmse_factor,
            Spec("", "vegetation: higher above the DEM than this x the ground fit's RMSE")
                .Range(0.0, 100));
    v.Field("min_m", min_m, Spec("m", "lower bound of the above-ground threshold").Min(0.0));
    v.Field("fixed_m", fixed_m,
            Spec("m", "fixed above-ground threshold (> 0 replaces rmse_factor)").Min(0.0));
  }
};

/// Stems: vegetation points in the height slice [slice_min_m, slice_max_m] above the DEM,
/// Euclidean clusters (gap_m) that are narrow and tall enough.
struct StemOptions {
  double slice_min_m = 1.0;            ///< Bottom of the stem slice above the DEM, m.
  double slice_max_m = 2.5;            ///< Top of the stem slice above the DEM, m.
  double gap_m = 0.1;                  ///< Euclidean clustering distance in the slice, m.
  int min_points = 15;                 ///< Fewer points: not a stem.
  double max_width_m = 1.2;            ///< Wider clusters (x-y extent) are not stems, m.
  double min_vertical_fraction = 0.4;  ///< The cluster spans at least this of the slice.
  double merge_distance_m = 0.3;       ///< Stem clusters closer (x-y centres) are one stem, m.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("slice_min_m", slice_min_m, Spec("m", "stem slice bottom above the DEM").Min(0.0));
    v.Field("slice_max_m", slice_max_m, Spec("m", "stem slice top above the DEM").Min(0.0));
    v.Field("gap_m", gap_m,
            Spec("m", "Euclidean clustering gap in the stem slice").Range(0.005, 5));
    v.Field("min_points", min_points, Spec("points", "a stem has at least this many").Min(3));
    v.Field("max_width_m", max_width_m,
            Spec("m", "a cluster wider (x-y extent) than this is not a stem").Range(0.01, 20));
    v.Field("min_vertical_fraction", min_vertical_fraction,
            Spec("", "a stem spans at least this fraction of the slice's height").Range(0.0, 1.0));
    v.Field("merge_distance_m", merge_distance_m,
            Spec("m", "stem clusters whose x-y centres are closer are one stem").Min(0.0));
  }
};

/// Diameter at breast height: a circle fit (RANSAC over 3-point circles, then geometric
/// Levenberg-Marquardt on the inliers) to the stem's points within band_m of breast height.
struct DbhOptions {
  double breast_height_m = 1.3;  ///< Breast height above the DEM, m.
  double band_m = 0.25;          ///< Half height of the band fitted, m.
  int min_points = 10;           ///< Fewer band points: no DBH (position from the slice).
  double inlier_m = 0.04;        ///< RANSAC inlier distance to the circle, m.
  int ransac_iterations = 200;   ///< RANSAC draws.
  double min_arc_deg = 60.0;     ///< Inliers must cover at least this arc.
  double max_dbh_m = 1.5;        ///< Larger circles are rejected, m.
  /// A DBH is kept only when its standard error (2 x the fit's radius sigma) is at most this;
  /// the along-ray refit (run mapper) is taken only when its own is.
  double max_dbh_sigma_m = 0.02;
  /// Prior standard deviation of each keyframe's x-y offset in the along-ray refit, m (0: none).
  double keyframe_sigma_m = 0.02;

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("breast_height_m", breast_height_m, Spec("m", "breast height above the DEM").Min(0.0));
    v.Field("band_m", band_m,
            Spec("m", "half height of the band fitted around breast height").Range(0.01, 5));
    v.Field("min_points", min_points, Spec("points", "band points needed for a DBH").Min(3));
    v.Field("inlier_m", inlier_m, Spec("m", "RANSAC inlier distance to the circle").Range(1e-4, 1));
    v.Field("ransac_iterations", ransac_iterations,
            Spec("", "RANSAC draws of 3-point circles").Range(1, 100000));
    v.Field("min_arc_deg", min_arc_deg,
            Spec("deg", "the inliers cover at least this arc of the circle").Range(0.0, 360));
    v.Field("max_dbh_m", max_dbh_m, Spec("m", "larger fitted diameters are rejected").Min(0.01));
    v.Field("max_dbh_sigma_m", max_dbh_sigma_m,
            Spec("m",
                 "a DBH is kept only when its standard error (2 x the fit's Gauss-Newton radius "
                 "sigma) is at most this; the along-ray refit likewise, else the circle fit stays")
                .Min(0.0));
    v.Field("keyframe_sigma_m", keyframe_sigma_m,
            Spec("m",
                 "the run mapper's along-ray refit gives each keyframe an x-y offset with this "
                 "prior standard deviation (pose error between keyframes smearing a stem; "
                 "tree_rays.hpp); 0: the returns as one rigid cloud")
                .Range(0.0, 1));
  }
};

/// Stem-seeded region growing over a voxel graph of the vegetation points: each occupied voxel
/// goes to the stem nearest along the graph (multi-source Dijkstra).
struct SegmentationOptions {
  double voxel_m = 0.2;         ///< Voxel edge of the graph, m.
  int neighbour_voxels = 1;     ///< Voxels within this many steps (per axis) are linked.
  double max_radius_m = 8.0;    ///< Voxels farther (x-y) from their stem stay unassigned, m.
  double radial_penalty = 2.0;  ///< Extra cost per metre a step moves away from its stem (x-y).
  int min_tree_points = 30;     ///< Trees with fewer points are dropped.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("voxel_m", voxel_m, Spec("m", "voxel edge of the region-growing graph").Range(0.01, 5));
    v.Field("neighbour_voxels", neighbour_voxels,
            Spec("voxels", "voxels within this many steps per axis are linked").Range(1, 5));
    v.Field("max_radius_m", max_radius_m,
            Spec("m", "points farther (x-y) from their stem stay unassigned").Min(0.1));
    v.Field("radial_penalty", radial_penalty,
            Spec("", "growing: extra path cost per metre a step moves away (x-y) from its stem")
                .Range(0.0, 100));
    v.Field("min_tree_points", min_tree_points,
            Spec("points", "trees with fewer points are dropped").Min(1));
  }
};

/// Crown radius: the given percentile of the x-y distances from the stem of the tree's points
/// higher than crown_min_height_fraction x its height.
struct CrownOptions {
  double percentile = 95.0;                ///< Percentile of the distances.
  double crown_min_height_fraction = 0.3;  ///< Crown points are above this x the tree height.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("percentile", percentile,
            Spec("%", "crown radius: percentile of the crown points' x-y distances to the stem")
                .Range(1, 100));
    v.Field(
        "crown_min_height_fraction", crown_min_height_fraction,
        Spec("", "crown points are higher than this fraction of the tree height").Range(0.0, 1.0));
  }
};

/// Gaussian kernel density of trees per hectare over the plot.
struct DensityOptions {
  double bandwidth_m = 0.0;      ///< Kernel standard deviation, m; 0: Scott's rule per axis.
  double min_bandwidth_m = 2.0;  ///< Scott's bandwidth is raised to at least this, m.
  double cell_m = 0.5;           ///< Raster cell, m.

  void Visit(core::ConfigVisitor& v) {
    using core::Spec;
    v.Field("bandwidth_m", bandwidth_m,
            Spec("m", "kernel standard deviation (0: Scott's rule, sigma * n^(-1/6) per axis)")
                .Min(0.0));
    v.Field("min_bandwidth_m", min_bandwidth_m,
            Spec("m", "Scott's bandwidth is raised to at least this").Min(0.0));
    v.Field("cell_m", cell_m, Spec("m", "cell of the density raster").Range(0.01, 1000));
  }
};

/// The `vegetation.trees:` section.
struct TreeOptions {
  AboveGroundOptions above_ground;
  StemOptions stem;
  DbhOptions dbh;
  SegmentationOptions segmentation;
  CrownOptions crown;
  DensityOptions density;

  void Visit(core::ConfigVisitor& v) {
    v.Section("above_ground", above_ground, "which points are vegetation (height above the DEM)");
    v.Section("stem", stem, "stem detection in a height slice");
    v.Section("dbh", dbh, "diameter at breast height by circle fit");
    v.Section("segmentation", segmentation, "stem-seeded region growing into tree instances");
    v.Section("crown", crown, "crown radius");
    v.Section("density", density, "Gaussian kernel density map of trees per hectare");
  }
};

}  // namespace fieldslam::mappers::vegetation
