#pragma once
/// Aligning an estimate to its reference before APE/RPE: none, SE(3) or Sim(3) Umeyama, scale
/// only, origin, each optionally from the first N poses. The input is never modified; the
/// alignment is a value that is part of every result.
///
/// Umeyama (S. Umeyama, "Least-squares estimation of transformation parameters between two
/// point patterns", IEEE PAMI 1991, eqs. 34-43), as evo/core/geometry.py umeyama_alignment:
///   mu_x, mu_y means; sigma_x^2 = 1/n sum |x_i - mu_x|^2; C = 1/n sum (y_i - mu_y)(x_i - mu_x)^T
///   C = U D V^T; S = diag(1, 1, det(U) det(V) < 0 ? -1 : 1); R = U S V^T;
///   c = tr(D S) / sigma_x^2 (Sim3, else 1); t = mu_y - c R mu_x.
/// Applying it follows evo's PosePath3D.align: positions are scaled by c first, then every pose
/// is left-multiplied by [R | t]. Scale only (evo `-s` without `-a`) applies c alone. Origin
/// (evo --align_origin) left-multiplies by T_ref0 * T_est0^-1 (inverse with R^T).
///
/// Degenerate input is a core::Error of kind kNumerical: fewer than 3 poses, a covariance of
/// rank < 2 (all positions collinear or equal), zero spread of the estimate for Sim3.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "io/trajectory_io.hpp"

namespace fieldslam::eval {

using io::Pose34;

/// Which alignment to apply to the estimate.
enum class AlignmentMode {
  kNone,       ///< Use the estimate as it is.
  kSE3,        ///< Rotation and translation (evo -a).
  kSim3,       ///< Rotation, translation and scale (evo -a -s).
  kScaleOnly,  ///< Scale from Sim3 Umeyama, no rotation or translation (evo -s).
  kOrigin,     ///< Move the first estimated pose onto the first reference pose.
};

/// Lower-case name ("none", "se3", "sim3", "scale", "origin").
const char* ToString(AlignmentMode mode);

/// Alignment request.
struct AlignmentOptions {
  AlignmentMode mode = AlignmentMode::kNone;  ///< What to estimate.
  long n_to_align = -1;  ///< Use the first N associated poses (-1: all), evo --n_to_align.
};

/// An estimated alignment: p_ref ~= scale * rotation * p_est + translation.
struct Alignment {
  AlignmentMode mode = AlignmentMode::kNone;               ///< What was estimated.
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< R_ref_est.
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();   ///< t, m.
  double scale = 1.0;                                      ///< c (1 unless Sim3 or scale only).
  std::size_t poses_used = 0;  ///< Poses the estimate was computed from.
  /// Set when the positions alone could not fix the rotation (a straight path): how it was
  /// fixed instead (empty otherwise).
  std::string note;
  /// The 4x4 [c R | t; 0 1] as evo stores it (alignment_transformation_sim3). For scale-only
  /// alignment evo stores the full Umeyama Sim3 although only the scale is applied.
  Eigen::Matrix4d Sim3Matrix() const;
};

/// Result of the Umeyama estimate.
struct UmeyamaResult {
  Eigen::Matrix3d rotation;         ///< R.
  Eigen::Vector3d translation;      ///< t, m.
  double scale = 1.0;               ///< c.
  Eigen::Vector3d singular_values;  ///< D of the covariance (diagnostic).
};

/// Umeyama's least-squares similarity mapping points x (3xn) onto y (3xn).
UmeyamaResult Umeyama(const Eigen::Matrix3Xd& x, const Eigen::Matrix3Xd& y, bool with_scale);

/// Estimates the alignment of `est` onto `ref` (same length, already associated).
Alignment EstimateAlignment(const std::vector<Pose34>& ref, const std::vector<Pose34>& est,
                            const AlignmentOptions& options);

/// A copy of `est` with the alignment applied (the input is left untouched).
std::vector<Pose34> ApplyAlignment(const Alignment& alignment, const std::vector<Pose34>& est);
/// Applies the alignment to `poses` in place (for callers that own a copy already).
void ApplyAlignmentInPlace(const Alignment& alignment, std::vector<Pose34>& poses);

}  // namespace fieldslam::eval
