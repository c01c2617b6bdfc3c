#pragma once
/// Measurements for the graph (core/graph_constraints.hpp) -> factors of the window, plus the
/// priors the estimator needs (gauge, initial speed and biases, alignment, clock offset).

#include <optional>
#include <vector>

#include "backends/backend_options.hpp"
#include "backends/sliding_window.hpp"
#include "core/graph_constraints.hpp"
#include "frontends/frontend.hpp"

namespace fieldslam::backends {

/// A square root S of a symmetric PSD information matrix (S^T S = information); directions
/// with non-positive eigenvalues get no weight.
Eigen::MatrixXd SqrtInformation(const Eigen::MatrixXd& information);

/// Relative pose between two keyframes.
WindowFactor MakeRelativePoseFactor(const core::RelativePoseConstraint& c, std::int64_t from_id,
                                    std::int64_t to_id);
/// Preintegrated IMU between two keyframes.
WindowFactor MakeImuFactor(const core::ImuConstraint& c, std::int64_t i, std::int64_t j);

/// The keyframes a GNSS position is attached to.
struct PositionBracket {
  std::int64_t a = 0;             ///< Earlier keyframe.
  core::Timestamp a_ns = 0;       ///< Its stamp.
  std::optional<std::int64_t> b;  ///< Later keyframe (none: the fix sits on a).
  core::Timestamp b_ns = 0;       ///< Its stamp.
};
/// GNSS position through the alignment (and clock offset when bracketed by two keyframes).
WindowFactor MakePositionFactor(const core::PositionConstraint& c, const PositionBracket& bracket,
                                bool yaw_only, const WindowOptions& options);

/// Prior on a keyframe pose (the gauge of the first keyframe).
WindowFactor MakePosePrior(std::int64_t id, const core::SE3& T_world_body,
                           const core::Matrix6d& information);
/// Prior on a keyframe's [v, b_g, b_a].
WindowFactor MakeSpeedBiasPrior(std::int64_t id, const core::NavState& state,
                                const Eigen::Matrix<double, 9, 1>& sigmas);
/// Prior on the clock offset.
WindowFactor MakeTimeOffsetPrior(double offset_s, double sigma_s);
/// Prior on the alignment block from its initial closed-form fit.
WindowFactor MakeAlignmentPrior(const frontends::GeoAlignment& a, double translation_sigma_m,
                                double rotation_sigma_rad);

/// Values of the alignment block: [t q] (full) or [tx ty tz yaw] (yaw-only).
std::vector<double> AlignmentValues(const frontends::GeoAlignment& a);
/// The alignment for block values.
core::SE3 AlignmentFromValues(const std::vector<double>& values);

}  // namespace fieldslam::backends
