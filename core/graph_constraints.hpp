#pragma once
/// Measurements for the graph: what a frontend hands the backend. Frontends never see the
/// solver (DESIGN.md); they express what they measured with these value types, stamped with
/// the keyframe stamps the estimator told them (frontends/api/frontend.hpp), and hand each as a
/// GraphConstraint (EstimatorContext::Add). The backend's table of factor makers
/// (backends/constraint_makers.hpp) turns each kind into factors of the window and of the
/// archive every global solve reads. A new kind of measurement is one value type here, one
/// alternative of GraphConstraint and one maker.
///
/// Tangent conventions follow factors/parameter_layout.hpp: a pose difference is
/// [dt (m), dphi (rad)] with the rotation part in the body frame.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <variant>

#include "core/preintegrated_imu.hpp"
#include "core/se3.hpp"
#include "core/time.hpp"

namespace fieldslam::core {

/// A measured motion between two keyframes: T_from_to = T_world_from^-1 T_world_to.
struct RelativePoseConstraint {
  Timestamp from_ns = 0;  ///< Stamp of the earlier keyframe, ns.
  Timestamp to_ns = 0;    ///< Stamp of the later keyframe, ns.
  SE3 T_from_to;          ///< The measured motion (body frames).
  /// Information of [dt (m, in `from`), dphi (rad)] of the motion, 6x6, symmetric PSD. Rows
  /// with zero information (degenerate directions) carry no constraint.
  Matrix6d information = Matrix6d::Identity();
  std::string source;  ///< Frontend name, for logs and timing ("lidar", "odometry", ...).
  /// A place-recognition result (a loop closure), which can be wrong where odometry is not:
  /// the estimator gives it backend.loop_loss.
  bool loop_closure = false;
};

/// A measured position of a point on the body (a GNSS antenna) in a geo-frame that may differ
/// from the estimator's world frame by an unknown rigid alignment and time offset.
struct PositionConstraint {
  Timestamp stamp_ns = 0;  ///< Measurement stamp on the measuring clock, ns.
  Eigen::Vector3d p_geo = Eigen::Vector3d::Zero();           ///< Position in the geo-frame, m.
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();  ///< Of p_geo, m^2.
  Eigen::Vector3d p_body_antenna = Eigen::Vector3d::Zero();  ///< Lever arm in the body, m.
  std::string source = "gnss";                               ///< Frontend name.
};

/// A preintegrated IMU interval between two keyframes (its own stamps say which).
struct ImuConstraint {
  PreintegratedImu preintegrated;  ///< Deltas, bias Jacobians and covariance.
  std::string source = "imu";      ///< Frontend name.
};

/// A rectified stereo camera on the body, registered once by a frontend that hands the graph
/// stereo landmark observations (pixels of the rectified left camera; the right camera sits at
/// +baseline_m along its x axis).
struct StereoCameraModel {
  double fx = 0.0;          ///< Focal length along x, px.
  double fy = 0.0;          ///< Focal length along y, px.
  double cx = 0.0;          ///< Principal point x, px.
  double cy = 0.0;          ///< Principal point y, px.
  double baseline_m = 0.0;  ///< Left-to-right camera distance, m.
  SE3 T_body_camera;        ///< Rectified left camera in the body (calibrated, held constant).
  std::string source = "visual";  ///< Frontend name.
};

/// One keyframe's stereo observation of a landmark parametrized by its inverse depth in an
/// anchor keyframe (factors/stereo_reprojection_factor.hpp). target_ns == anchor_ns is the
/// anchor's own observation (its right image constrains the inverse depth alone).
struct StereoLandmarkObservation {
  std::int64_t landmark_id = -1;  ///< Unique for the frontend's life.
  Timestamp anchor_ns = 0;        ///< Keyframe the landmark is anchored in.
  /// Normalized (x/z, y/z) of the landmark in the anchor's rectified left camera.
  Eigen::Vector2d anchor_bearing = Eigen::Vector2d::Zero();
  Timestamp target_ns = 0;  ///< Keyframe of this observation.
  /// Measured (u_left, v, u_right), px; u_right NaN when the right image has no match.
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();
  double sigma_px = 1.0;               ///< Pixel noise (1 sigma) of u_left, v, u_right, px.
  double initial_inverse_depth = 0.0;  ///< 1/z in the anchor from its stereo match, 1/m.
  std::string source = "visual";       ///< Frontend name.
};

/// Takes back a loop closure handed earlier (a RelativePoseConstraint with loop_closure, same
/// stamps and source): its consistency guard found it outside the consistent set. Its factors
/// leave the global graph, the final batch and the window; what the window already folded into
/// its marginalization prior, and the online pose graph's summary edges made while it was in
/// the window, keep its trace.
struct LoopWithdrawal {
  Timestamp from_ns = 0;  ///< The loop's earlier keyframe stamp, ns.
  Timestamp to_ns = 0;    ///< Its later keyframe stamp, ns.
  std::string source;     ///< Frontend name of the loop.
};

/// A measured pose of a keyframe in the world frame: a registration against a saved map in
/// localization-only mode (estimator.mode: localize), whose world is the map's.
struct MapPoseConstraint {
  Timestamp stamp_ns = 0;  ///< Stamp of the keyframe, ns.
  SE3 T_world_body;        ///< The measured pose.
  /// Information of [dt (m, world frame), dphi (rad, body frame)], 6x6, symmetric PSD; rows
  /// with zero information (the registration's degenerate directions) carry no constraint.
  Matrix6d information = Matrix6d::Zero();
  std::string source;  ///< Frontend name ("lidar").
};

/// What a frontend hands the graph. The estimator attaches the kinds in this order at each
/// keyframe (each kind in the order handed), so the window's factor order does not depend on
/// which frontend ran first.
using GraphConstraint =
    std::variant<RelativePoseConstraint, ImuConstraint, StereoCameraModel,
                 StereoLandmarkObservation, PositionConstraint, LoopWithdrawal, MapPoseConstraint>;

}  // namespace fieldslam::core
