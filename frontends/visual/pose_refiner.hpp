#pragma once
/// Pose of a rectified stereo camera from landmark matches: PnP-RANSAC (cv::solvePnPRansac on
/// the left pixels, started from the prediction) rejects gross outliers, then a robust
/// Levenberg-Marquardt refinement on the stereo residuals
///   r = [fx X/Z + cx, fy Y/Z + cy, fx (X - b)/Z + cx] - [u_left, v, u_right],  p = T_cw P
/// (the u_right row only where the frame has a stereo match) whitened by
///   S = sigma^2 I + J_p R_cw Sigma_P R_cw^T J_p^T   (pixel noise + the landmark's covariance),
/// with a Huber kernel, in rounds that re-classify every match by chi2 = r^T S^-1 r at the
/// current pose (ORB-SLAM2's Optimizer::PoseOptimization, with the landmark covariance added).
/// The perturbation is on the right of T_world_camera, xi = (rho, phi) (core/se3.hpp), where
/// dp/dxi = [-I, [p]x]. The information returned is sum J^T S^-1 J over the final inliers,
/// without robust weights.

#include <Eigen/Core>
#include <vector>

#include "core/se3.hpp"
#include "frontends/visual/stereo_rectifier.hpp"
#include "frontends/visual/visual_options.hpp"

namespace fieldslam::frontends::visual {

/// One landmark observed in the current frame.
struct PoseObservation {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();     ///< Landmark, m (rectified world).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< Of p_world, m^2.
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();       ///< Observed left pixel (u, v), px.
  double u_right = 0.0;    ///< Observed right column, px (when has_right).
  bool has_right = false;  ///< The feature has a stereo match.
  double sigma_px = 1.0;   ///< Pixel noise (1 sigma), px.
};

/// Outcome of the pose estimate.
struct PoseEstimate {
  bool ok = false;           ///< RANSAC found a model and the refinement converged.
  core::SE3 T_world_camera;  ///< Estimated pose (rectified camera in world).
  core::Matrix6d information = core::Matrix6d::Zero();  ///< Of xi at the solution.
  std::vector<char> inlier;                             ///< Per observation.
  int ransac_inliers = 0;                               ///< Inliers of the refinement's start pose.
  bool started_from_ransac = false;  ///< The PnP-RANSAC pose beat the prediction.
  int inliers = 0;                   ///< Inliers after the refinement.
  int iterations = 0;                ///< LM iterations over all rounds.
  double rms_whitened = 0.0;         ///< RMS of sqrt(chi2) over inliers.
};

/// PnP-RANSAC from `T_world_camera_guess`, then the robust stereo refinement, started from the
/// RANSAC pose or the guess, whichever reprojects more left pixels within ransac_threshold_px.
PoseEstimate EstimatePose(const std::vector<PoseObservation>& observations,
                          const core::SE3& T_world_camera_guess, const RectifiedCamera& camera,
                          const TrackingOptions& options);

/// The robust stereo refinement alone, from `T_world_camera` with an initial inlier mask.
PoseEstimate RefinePose(const std::vector<PoseObservation>& observations,
                        const core::SE3& T_world_camera, std::vector<char> inlier,
                        const RectifiedCamera& camera, const TrackingOptions& options);

}  // namespace fieldslam::frontends::visual
