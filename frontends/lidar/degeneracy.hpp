#pragma once
/// AnalyzeDegeneracy: which directions a scan-to-map registration constrains.
///
/// Input is the point-to-plane Hessian H = sum_i w_i J_i^T J_i, J_i = n_i^T [I, -[p_i]x], in
/// the tangent x = (rho, phi) of T_target_source perturbed on the right (source frame, origin at
/// the sensor). The decision is taken on the whole 6x6 system, the same analysis as ICP's
/// solution remapping (registration.cpp): rotation scaled by the RMS range L of the matches,
/// y = (rho, L phi) = S^-1 x, and normalized per match, Hn = S H S / count, whose eigenvalues
/// are unit-free fractions (a unit normal adds trace 1 to the translation block). A mode whose
/// fraction is below the threshold is poorly constrained: ICP held it at the prediction and
/// the frontend hands the graph only a weak floor along it. Coupled modes are found: the slide
/// along a curved canal seen on its two bank slopes comes with the yaw that keeps the banks
/// aligned (cf. Zhang, Kaess and Singh, "On degeneracy of optimization-based state estimation
/// problems", ICRA 2016, who threshold the eigenvalues of the full Hessian).
///
/// The split per-block fractions (translation by sum_i w_i, rotation by sum_i w_i |p_i|^2, with
/// their own threshold, `min_plane_fraction`) are kept as a coarse description (`degenerate`:
/// some block axis is very weak); they ignore the coupling. What the frontend flags, logs and
/// distrusts is the 6x6 analysis (`well_constrained`, `degenerate_modes`) at the remapping's
/// threshold. Measured: the synthetic courtyard's weakest mode is 0.018 (a roll/pitch mode, L
/// 23 m), the corridor's 6e-5 (its axis) and 0.010; the canal's axis 0.002-0.02.

#include <Eigen/Core>
#include <array>
#include <cstddef>

#include "core/se3.hpp"

namespace fieldslam::frontends::lidar {

/// The sums a Hessian comes with.
struct HessianSums {
  std::size_t count = 0;             ///< Matches in H.
  double range2_sum = 0.0;           ///< Sum of |p_i|^2 (sensor to point), m^2.
  double weight_sum = 0.0;           ///< Sum of the robust weights w_i.
  double weighted_range2_sum = 0.0;  ///< Sum of w_i |p_i|^2, m^2.
};

/// The normalized 6x6 modes of a Hessian (the remapping's and the report's analysis).
struct HessianModes {
  double range_scale_m = 1.0;                              ///< L: RMS range of the matches, m.
  core::Vector6d eigenvalues = core::Vector6d::Zero();     ///< Fractions of Hn, ascending.
  core::Matrix6d directions = core::Matrix6d::Identity();  ///< Unit columns in y = (rho, L phi).
  /// x = S y with S = diag(I, I / L).
  core::Matrix6d Scale() const;
};

/// Eigen-decomposition of S H S / count (H about the sensor, tangent (rho, phi)).
HessianModes AnalyzeModes(const core::Matrix6d& hessian, std::size_t count, double range2_sum);

/// Per-direction constraint of a registration, in the source (scan) frame.
struct DegeneracyReport {
  HessianModes modes;                      ///< The 6x6 analysis.
  std::array<bool, 6> well_constrained{};  ///< Per mode: fraction >= mode threshold.
  bool degenerate_modes = true;            ///< Some 6x6 mode is below it (or no matches).
  Eigen::Vector3d translation_eigenvalues = Eigen::Vector3d::Zero();     ///< Fractions, ascending.
  Eigen::Matrix3d translation_directions = Eigen::Matrix3d::Identity();  ///< Columns, unit.
  Eigen::Vector3d rotation_eigenvalues = Eigen::Vector3d::Zero();        ///< Fractions, ascending.
  Eigen::Matrix3d rotation_directions = Eigen::Matrix3d::Identity();     ///< Columns, unit axes.
  std::array<bool, 3> translation_well_constrained{};  ///< Split block, per column.
  std::array<bool, 3> rotation_well_constrained{};     ///< Split block, per column.
  bool degenerate = true;  ///< Some split block axis is below the block threshold.

  /// The translation direction (unit, source frame) of the weakest degenerate 6x6 mode, zero
  /// when no mode is degenerate or the weakest is a pure rotation.
  Eigen::Vector3d WeakestTranslation() const;
};

/// The 6x6 analysis of `hessian` with `sums`; modes with fractions below `mode_fraction` are
/// flagged. The split block fractions use the weighted sums and `block_fraction`.
DegeneracyReport AnalyzeDegeneracy(const core::Matrix6d& hessian, const HessianSums& sums,
                                   double mode_fraction, double block_fraction);

/// Keeps `info` (tangent (rho, phi) of the source) only along the modes of `m` flagged in
/// `keep`; along the others it puts a weak floor, sigma^2 = |v_t|^2 st^2 + |v_r|^2 (L sr)^2 in
/// the modes' y = (rho, L phi) units (st in m, sr in rad), or nothing when st <= 0.
core::Matrix6d ProjectOntoModes(const core::Matrix6d& info, const HessianModes& m,
                                const std::array<bool, 6>& keep, double floor_translation_m,
                                double floor_rotation_rad);

}  // namespace fieldslam::frontends::lidar
