#pragma once
/// Scan-to-map registration: robust ICP against a VoxelHashMap in the shape of KISS-ICP's
/// (Vizzo et al. 2023, eqs. 9-12), with point-to-plane residuals where the map is planar.
///
/// Each Gauss-Newton step linearizes with the left perturbation T <- Exp(dx) T. A match whose
/// map voxel is planar (cached PCA normal n) gives r = n.(T p - q), J = [n; (T p) x n]; any
/// other match gives the point-to-point r = T p - q, J = [I, -[T p]x]. Both are weighted with
/// the Geman-McClure kernel w = k^2 / (k + r^2)^2 and (sum w J^T J) dx = -sum w J^T r is
/// solved; matches farther than max_correspondence_m are dropped. With remap_fraction > 0 the
/// step is solved only along the well-constrained eigen-directions of the whole 6x6 system
/// (taken about the sensor, unit-free; registration.cpp RemappedStep), so a near-null mode (the
/// axis of a canal seen only on its two bank slopes, with the rotation coupled to it) keeps the
/// guess instead of sliding to wherever sensor-fixed artefacts pull it (measured on the
/// simulated canal: 0.44 m from the truth with plain Gauss-Newton, test/frontends/lidar/
/// sim_canal_test.cpp); KITTI and Ouster figures are unchanged (nothing is that weak there).
/// Correspondence search and the normal equations run in one fused TBB reduction over the source
/// points, a deterministic one (fixed split and join order), so that the sums' rounding, which
/// ICP's thresholds amplify, is the same in every run and runs repeat exactly.
///
/// Map choice, by measurement on the six KITTI 00 scans against the reference registration of
/// test/frontends/lidar/real_data_test.cpp (worst per-frame difference): matching the nearest
/// map point and using its voxel's normal, 13.4 mm / 0.040 deg; matching the voxel planes
/// directly (centroid + normal, Gaussian voxels as in VGICP/NDT; match_voxel_planes) 27.4 mm /
/// 0.074 deg for about 20 % less time, so the bounded-points voxel map with cached normals is
/// the default. Point-to-point residuals for non-planar voxels (point_to_point) are off: they
/// brought back the ring bias below.
///
/// Why not pure point-to-point as KISS-ICP: measured on the synthetic courtyard (perfect ring
/// pattern), point-to-point from a 0.6 m / 6 deg offset stopped at 0.02 m / 0.3 deg, pulled
/// back by the ground rings that repeat in the sensor frame; the planar terms only constrain
/// the ground along its normal. Its Hessian would also be blind to degeneracy (an isotropic
/// translation block whatever the geometry).
///
/// The information reported is the point-to-plane Hessian of the planar matches at the
/// solution, in the tangent (rho, phi) of T_target_source perturbed on the right, i.e. in the
/// source (scan) frame. It is in units of 1/m^2 of residual: divide by the point noise
/// variance (m^2) for an information matrix.

#include <Eigen/Core>
#include <vector>

#include "core/config.hpp"
#include "core/se3.hpp"
#include "frontends/lidar/degeneracy.hpp"
#include "frontends/lidar/voxel_hash_map.hpp"

namespace fieldslam::frontends::lidar {

/// Options of the ICP loop and its diagnostics.
struct RegistrationOptions {
  int max_iterations = 100;             ///< Gauss-Newton steps at most, count.
  double convergence_threshold = 1e-4;  ///< Stop when |dx| falls below (m and rad mixed).
  double min_plane_fraction = 0.005;    ///< Eigenvalue fraction below which a direction is
                                        ///< degenerate in the split blocks, and of the
                                        ///< 6x6 modes when remapping is off (degeneracy.hpp), 1.
  bool point_to_point = false;          ///< Also use matches in non-planar voxels (3-D residual).
  bool match_voxel_planes = false;      ///< Match voxel planes (centroid, normal), not points.
  /// Plane matches farther from their map point are not used (0: off), m. A voxel's normal is
  /// tilted by the range noise; used far from the voxel's points (a scan's new ground ahead
  /// matched to the edge of the map) the tilt reads as a residual along the surface, which
  /// pulls the scan back along a direction the scene does not constrain (a canal's axis).
  double max_plane_match_m = 0.0;
  double remap_fraction = 0.02;  ///< Normalized eigenvalue below which ICP leaves a
                                 ///< direction at the guess (0: off), 1.
  /// Stop when the normal equations repeat one of the last few iterations' (same match count,
  /// squared error to 1e-9) with a step below 1 cm: correspondences cycling between two or
  /// three sets never reach the threshold, and every pose of the cycle is as good. LidarOdometry
  /// applies it to scans it predicts itself (not with an IMU's prediction).
  bool stop_on_cycle = false;

  void Visit(core::ConfigVisitor& v) {
    v.Field("max_iterations", max_iterations,
            core::Spec("", "maximum Gauss-Newton iterations of one registration").Range(1, 1000));
    v.Field("convergence_threshold", convergence_threshold,
            core::Spec("", "stop when the update norm |dx| (m, rad) falls below").Min(0.0));
    v.Field("point_to_point", point_to_point,
            core::Spec("", "also use point-to-point residuals where the map is not planar"));
    v.Field("match_voxel_planes", match_voxel_planes,
            core::Spec("",
                       "match each point to the nearest planar voxel's plane (centroid and "
                       "normal) instead of its nearest map point"));
    v.Field("stop_on_cycle", stop_on_cycle,
            core::Spec("",
                       "stop ICP when its normal equations repeat (correspondences cycling "
                       "between a few sets) below a 1 cm step, on scans without an external "
                       "(IMU) prediction; LiDAR-only configs turn it on (a few scans otherwise "
                       "run to max_iterations)"));
    v.Field("max_plane_match_m", max_plane_match_m,
            core::Spec("m",
                       "plane matches farther than this from their nearest map point are not "
                       "used (0: off); a noisy voxel normal extrapolated far pulls along the "
                       "surface")
                .Min(0.0));
    v.Field("remap_fraction", remap_fraction,
            core::Spec("",
                       "normalized eigenvalue of the whole 6x6 system below which a direction "
                       "keeps the prediction during ICP (solution remapping; 0: off)")
                .Range(0.0, 1.0));
    v.Field("min_plane_fraction", min_plane_fraction,
            core::Spec("",
                       "normalized Hessian eigenvalue below which a translation or rotation "
                       "axis is reported degenerate; the 6x6 modes the LiDAR frontend distrusts "
                       "use remap_fraction (this value when remapping is off)")
                .Range(0.0, 1.0));
  }
};

/// Radii of one registration (from the adaptive threshold or a recovery stage).
struct IcpRadii {
  double max_correspondence_m = 1.0;  ///< Matches farther are dropped, m.
  double kernel_m = 0.3;              ///< Geman-McClure scale, m.
};

/// The outcome of one registration (after small_gicp's RegistrationResult).
struct RegistrationResult {
  core::SE3 T_target_source;    ///< T_map_scan: maps source (scan) points into the map, m.
  bool converged = false;       ///< |dx| fell below the threshold before max_iterations.
  int iterations = 0;           ///< Gauss-Newton steps taken.
  std::size_t inliers = 0;      ///< Correspondences of the last step.
  std::size_t num_source = 0;   ///< Source points.
  double inlier_ratio = 0.0;    ///< inliers / num_source, 1.
  double rms_residual_m = 0.0;  ///< RMS distance of the last step's correspondences, m.
  core::Matrix6d hessian = core::Matrix6d::Zero();  ///< Point-to-plane Hessian, 1/m^2 (above).
  DegeneracyReport degeneracy;                      ///< Per-direction constraint from `hessian`.
};

/// How well a source cloud fits a map at a pose.
struct FitQuality {
  std::size_t inliers = 0;      ///< Source points with a map point within the radius.
  double inlier_ratio = 0.0;    ///< inliers / source points, 1.
  double rms_residual_m = 0.0;  ///< RMS distance of those inliers, m.
};

/// ICP of `source` (scan frame, m) against `map` from T_map_scan guess `initial`. Does not fill
/// hessian/degeneracy (see ComputeInformation). An empty map or source returns `initial`.
RegistrationResult AlignPointsToMap(const std::vector<Eigen::Vector3d>& source,
                                    const VoxelHashMap& map, const core::SE3& initial,
                                    const IcpRadii& radii, const RegistrationOptions& options);

/// Fills result.hessian and result.degeneracy at result.T_target_source; with `fit`, also the
/// FitQuality at `fit_radius_m` (m) from the same search pass.
void ComputeInformation(const std::vector<Eigen::Vector3d>& source, const VoxelHashMap& map,
                        const IcpRadii& radii, const RegistrationOptions& options,
                        RegistrationResult* result, double fit_radius_m = 0.0,
                        FitQuality* fit = nullptr);

/// The fraction of `source` within `radius_m` (m) of `map` at T_map_scan `pose`.
FitQuality EvaluateFit(const std::vector<Eigen::Vector3d>& source, const VoxelHashMap& map,
                       const core::SE3& pose, double radius_m);

}  // namespace fieldslam::frontends::lidar
