#pragma once
/// Relocalize: recovers a scan pose when the predicted registration fits poorly (fast yaw
/// without an IMU, a long gap, a wrong external prediction).
///
/// Tries yaw hypotheses about the sensor's z axis around the guess (every yaw_step_deg over
/// the full turn, the guess itself first), each coarse-to-fine: ICP against a coarse voxel map
/// of the local map (radius one coarse voxel) on a subsample of the source, then against the
/// fine map (radius one fine voxel). The hypothesis with the best FitQuality (inlier ratio at
/// fit_radius_m) wins. Cost: only paid on scans whose fit is below min_inlier_ratio or well
/// below the recent scans' (suspect_inlier_drop; frontends/lidar/fit_monitor.hpp).

#include <Eigen/Core>
#include <vector>

#include "core/config.hpp"
#include "core/se3.hpp"
#include "frontends/lidar/registration.hpp"
#include "frontends/lidar/voxel_hash_map.hpp"

namespace fieldslam::frontends::lidar {

/// Options of poor-fit detection and Relocalize.
struct RelocalizerOptions {
  bool enabled = true;                ///< Try to recover poor fits at all.
  double min_inlier_ratio = 0.6;      ///< A fit below this fraction is poor, 1.
  double fit_radius_m = 0.5;          ///< Radius of the fit's inlier test, m.
  double yaw_step_deg = 22.5;         ///< Spacing of the yaw hypotheses, deg.
  double coarse_voxel_m = 3.0;        ///< Voxel edge (and ICP radius) of the coarse stage, m.
  int stage_iterations = 25;          ///< ICP iterations per stage and hypothesis, count.
  int max_source_points = 1500;       ///< Source subsample used for the hypotheses, points.
  double suspect_inlier_drop = 0.15;  ///< A fit this far below the recent scans' is suspect, 1.
  bool previous_scan = true;          ///< Also recover by registering to the previous scan.

  void Visit(core::ConfigVisitor& v) {
    v.Field("enabled", enabled, core::Spec("", "re-localize scans whose fit is poor"));
    v.Field(
        "min_inlier_ratio", min_inlier_ratio,
        core::Spec("", "inlier fraction below which a registration is a poor fit").Range(0.0, 1.0));
    v.Field(
        "fit_radius_m", fit_radius_m,
        core::Spec("m", "a source point within this distance of the map is an inlier").Min(0.01));
    v.Field(
        "yaw_step_deg", yaw_step_deg,
        core::Spec("deg", "spacing of the yaw hypotheses over the full turn").Range(1.0, 180.0));
    v.Field("coarse_voxel_m", coarse_voxel_m,
            core::Spec("m", "voxel edge and ICP radius of the coarse stage").Min(0.1));
    v.Field("stage_iterations", stage_iterations,
            core::Spec("", "ICP iterations per stage and hypothesis").Range(1, 200));
    v.Field("max_source_points", max_source_points,
            core::Spec("", "source points used to test the hypotheses").Min(10));
    v.Field("suspect_inlier_drop", suspect_inlier_drop,
            core::Spec("",
                       "a registration whose inlier ratio falls this far below the median of "
                       "the recent scans' is suspect: it is re-localized too, and flagged when "
                       "no recovery fits better")
                .Range(0.0, 1.0));
    v.Field("previous_scan", previous_scan,
            core::Spec("",
                       "recoveries include a frame-to-frame registration against the previous "
                       "scan (coarse to fine from a 3 m radius), refined against the map"));
  }
};

/// Outcome of Relocalize.
struct RelocalizationResult {
  core::SE3 T_map_scan;       ///< Best hypothesis after both stages.
  FitQuality fit;             ///< Its fit on the subsample.
  int hypotheses = 0;         ///< Hypotheses tried.
  double yaw_offset_rad = 0;  ///< Yaw of the winning hypothesis relative to the guess, rad.
};

/// Searches yaw hypotheses around `guess` (T_map_scan) for the best fit of `source` to `map`.
RelocalizationResult Relocalize(const std::vector<Eigen::Vector3d>& source, const VoxelHashMap& map,
                                const core::SE3& guess, const RelocalizerOptions& options,
                                const RegistrationOptions& registration);

}  // namespace fieldslam::frontends::lidar
