#pragma once
/// Options of the backend and the estimator (`backend:` and `estimator:` sections).

#include <string>
#include <vector>

#include "core/config.hpp"

namespace fieldslam::backends {

/// The online global graph (backends/global_graph.hpp; `backend.global_graph:`).
struct GlobalGraphOptions {
  bool online = true;           ///< Solve the global graph while the run goes on.
  bool on_loop_closure = true;  ///< A new loop closure triggers a solve.
  int every_keyframes = 0;      ///< Also every this many keyframes (0: off).
  double gnss_trigger_m = 1.0;  ///< The window's alignment moved this far since the last, m.
  int max_iterations = 20;      ///< LM iterations of an online solve.
  /// Online solves over the pose graph summarized from the window (pose_graph.hpp); false:
  /// over every archived factor, as the final batch.
  bool pose_graph = true;
  double edge_sigma_m = 0.05;            ///< A summary edge's sigma without a window covariance.
  double edge_sigma_deg = 0.5;           ///< Its rotation sigma, deg.
  double revision_tolerance_m = 0.001;   ///< A solve republishes keyframes that moved this far.
  double revision_tolerance_deg = 0.01;  ///< Or turned this far, deg.

  void Visit(core::ConfigVisitor& v) {
    v.Field("online", online,
            core::Spec("",
                       "solve the global graph over every keyframe on a worker thread while the "
                       "run goes on, and publish the past keyframes it moves as new revisions"));
    v.Field("on_loop_closure", on_loop_closure,
            core::Spec("", "a loop closure handed to the graph triggers an online solve"));
    v.Field(
        "every_keyframes", every_keyframes,
        core::Spec("", "also trigger an online solve every this many keyframes (0: off)").Min(0));
    v.Field("gnss_trigger_m", gnss_trigger_m,
            core::Spec("m",
                       "trigger an online solve when the window moved the GNSS alignment's "
                       "translation this far since the last (0: off)")
                .Min(0.0));
    v.Field("max_iterations", max_iterations,
            core::Spec("", "Levenberg-Marquardt iterations of an online solve").Min(1));
    v.Field("pose_graph", pose_graph,
            core::Spec("",
                       "online solves over the pose graph summarized from the window (a relative "
                       "pose with its marginal information per keyframe that leaves it, the loop "
                       "closures, GNSS); false: over every archived factor, as the final batch"));
    v.Field("edge_sigma_m", edge_sigma_m,
            core::Spec("m", "a summary edge's translation sigma when the window has no covariance")
                .Min(1e-6));
    v.Field("edge_sigma_deg", edge_sigma_deg,
            core::Spec("deg", "a summary edge's rotation sigma when the window has no covariance")
                .Min(1e-6));
    v.Field("revision_tolerance_m", revision_tolerance_m,
            core::Spec("m",
                       "an online solve publishes a new revision of a past keyframe that moved "
                       "at least this far since its last revision")
                .Min(0.0));
    v.Field("revision_tolerance_deg", revision_tolerance_deg,
            core::Spec("deg", "or that turned at least this far").Min(0.0));
  }
};

/// The sliding window and its solver.
struct WindowOptions {
  int window_size = 10;                         ///< Keyframes kept; older ones are marginalized.
  std::string linear_solver = "dense_schur";    ///< Ceres linear solver of the window.
  int max_iterations = 10;                      ///< Levenberg-Marquardt iterations per solve.
  double max_solver_time_s = 0.2;               ///< Time budget of one window solve, s.
  int num_threads = 1;                          ///< Ceres threads (1 keeps runs bit-identical).
  double function_tolerance = 1e-6;             ///< Stop when the cost changes less (relative).
  double initial_trust_region_radius = 1e4;     ///< LM's first radius (damping 1/radius).
  bool compute_covariance = true;               ///< Marginal pose covariances for the PoseBus.
  bool final_batch = true;                      ///< After the stream, solve all keyframes at once.
  int batch_max_iterations = 50;                ///< Iterations of the final batch solve.
  bool variance_components = false;             ///< Re-weight the batch's factor groups (VCE).
  int variance_components_max_iterations = 10;  ///< Re-solves of variance component estimation.
  double variance_components_tolerance = 0.05;  ///< Stop when every factor is this close to 1.
  std::vector<std::string> variance_components_hold;  ///< Groups whose weights are kept.
  std::string gnss_loss = "huber";                    ///< Robust loss of GNSS residuals.
  double gnss_loss_scale = 3.0;                   ///< Whitened norm where it turns robust, sigma.
  std::string loop_loss = "cauchy";               ///< Robust loss of loop closures.
  double loop_loss_scale = 3.0;                   ///< Whitened norm where it turns robust, sigma.
  std::string odometry_loss = "none";             ///< Robust loss of odometry relative poses.
  double odometry_loss_scale = 2.0;               ///< Whitened norm where it turns robust, sigma.
  double marginalization_eigen_threshold = 1e-8;  ///< Relative eigenvalue cut of the prior.
  std::string landmark_loss = "huber";            ///< Robust loss of stereo reprojections.
  double landmark_loss_scale = 1.5;               ///< Whitened norm where it turns robust.
  double landmark_outlier_sigma = 6.0;            ///< Whitened norm beyond which one is dropped.
  std::string landmark_marginalization = "marginalize";  ///< Landmarks of the oldest keyframe.
  double landmark_min_depth_m = 0.2;                     ///< Nearer landmarks are removed, m.
  double landmark_max_depth_m = 500.0;                   ///< Farther (unobservable) ones too, m.
  int landmark_max_iterations = 3;  ///< LM iterations of a window solve with landmarks.
  GlobalGraphOptions global_graph;  ///< The online global graph.

  void Visit(core::ConfigVisitor& v) {
    v.Field("window_size", window_size,
            core::Spec("", "keyframes in the sliding window; older ones are marginalized")
                .Range(2, 1000));
    v.Field("linear_solver", linear_solver,
            core::Spec("", "Ceres linear solver of the window solve")
                .Choices({"dense_schur", "dense_qr", "dense_normal_cholesky",
                          "sparse_normal_cholesky", "sparse_schur"}));
    v.Field("max_iterations", max_iterations,
            core::Spec("", "Levenberg-Marquardt iterations per window solve").Min(1));
    v.Field("max_solver_time_s", max_solver_time_s,
            core::Spec("s", "time budget of one window solve").Min(1e-4));
    v.Field("num_threads", num_threads,
            core::Spec("", "Ceres threads; 1 keeps two runs bit-identical").Range(1, 256));
    v.Field("function_tolerance", function_tolerance,
            core::Spec("", "a solve stops when the relative cost change falls below this")
                .Range(0.0, 1.0));
    // Every window solve is a fresh Ceres problem, so LM starts at this radius each time. At
    // Ceres' default (1e4) its damping holds back the weakly constrained directions (the yaw
    // gauge, a canal's axis): on the canal the solve ends at the iteration cap short of the
    // minimum, and the window turns as a block from solve to solve (docs/LIDAR_CANAL.md). A
    // rejected step shrinks the radius, so a large one costs an iteration at worst.
    v.Field("initial_trust_region_radius", initial_trust_region_radius,
            core::Spec("",
                       "Levenberg-Marquardt's initial trust-region radius of each window, "
                       "batch and global-graph solve (its damping is 1/radius; Ceres' "
                       "default 1e4)")
                .Range(1.0, 1e16));
    v.Field("compute_covariance", compute_covariance,
            core::Spec("",
                       "compute the window poses' marginal covariances after each solve "
                       "(published on the PoseBus; zero when off)"));
    v.Field("final_batch", final_batch,
            core::Spec("",
                       "after the stream, re-solve all keyframes and factors at once "
                       "(SuiteSparse); the written trajectory is the batch result"));
    v.Field("batch_max_iterations", batch_max_iterations,
            core::Spec("", "iterations of the final batch solve").Min(1));
    v.Field("variance_components", variance_components,
            core::Spec("",
                       "after the final batch, estimate each factor group's variance factor "
                       "from its residuals and redundancy (variance component estimation: "
                       "odometry, loop closures, GNSS, IMU, ... each scaled), re-weight and "
                       "re-solve (backends/variance_components.hpp); the factors go to "
                       "diagnostics.json and run.log"));
    v.Field("variance_components_max_iterations", variance_components_max_iterations,
            core::Spec("", "re-weighted batch solves of variance component estimation at most")
                .Range(1, 50));
    v.Field("variance_components_tolerance", variance_components_tolerance,
            core::Spec("",
                       "variance component estimation stops once every group's new variance "
                       "factor is within this of 1 (0.05: 5 %)")
                .Range(1e-4, 1.0));
    v.Field("variance_components_hold", variance_components_hold,
            core::Spec("",
                       "factor groups variance component estimation keeps at their configured "
                       "weights (by source, e.g. [imu]; a frontend's loop closures are "
                       "\"<source> loop\"), e.g. a sensor with a calibrated noise model whose "
                       "information the others cannot separate from their own"));
    v.Field("gnss_loss", gnss_loss,
            core::Spec("", "robust loss of GNSS residuals").Choices({"none", "huber", "cauchy"}));
    v.Field(
        "gnss_loss_scale", gnss_loss_scale,
        core::Spec("sigma", "whitened GNSS residual norm where the loss turns robust").Min(1e-3));
    v.Field("loop_loss", loop_loss,
            core::Spec("",
                       "robust loss of loop-closure relative poses (a wrong closure is "
                       "down-weighted instead of bending the trajectory)")
                .Choices({"none", "huber", "cauchy"}));
    v.Field("loop_loss_scale", loop_loss_scale,
            core::Spec("sigma", "whitened loop-closure residual norm where the loss turns robust")
                .Min(1e-3));
    v.Field("odometry_loss", odometry_loss,
            core::Spec("",
                       "robust loss of the odometry relative poses between keyframes (LiDAR, "
                       "visual; not loop closures): a registration that contradicts the IMU by "
                       "many sigma is down-weighted instead of bending the velocity and biases")
                .Choices({"none", "huber", "cauchy"}));
    v.Field("odometry_loss_scale", odometry_loss_scale,
            core::Spec("sigma",
                       "whitened odometry relative-pose residual norm where the loss "
                       "turns robust")
                .Min(1e-3));
    v.Field("marginalization_eigen_threshold", marginalization_eigen_threshold,
            core::Spec("",
                       "eigenvalues of the marginal information below this fraction of "
                       "the largest are dropped as unobservable")
                .Range(0.0, 1.0));
    v.Field("landmark_loss", landmark_loss,
            core::Spec("", "robust loss of stereo landmark reprojections (tight visual coupling)")
                .Choices({"none", "huber", "cauchy"}));
    v.Field("landmark_loss_scale", landmark_loss_scale,
            core::Spec("sigma", "whitened reprojection residual norm where the loss turns robust")
                .Min(1e-3));
    v.Field("landmark_outlier_sigma", landmark_outlier_sigma,
            core::Spec("sigma",
                       "after each solve, landmark observations with a larger whitened "
                       "residual norm are removed as outliers")
                .Min(1.0));
    v.Field("landmark_max_iterations", landmark_max_iterations,
            core::Spec("",
                       "Levenberg-Marquardt iterations per window solve when the window holds "
                       "landmarks (tight visual coupling; in place of max_iterations): each "
                       "starts from the tracked prediction, and the final batch iterates on")
                .Min(1));
    v.Field("landmark_marginalization", landmark_marginalization,
            core::Spec("",
                       "landmarks anchored in the oldest keyframe: marginalized with it into "
                       "the prior (VINS-Mono) or dropped with their observations")
                .Choices({"marginalize", "drop"}));
    v.Field(
        "landmark_min_depth_m", landmark_min_depth_m,
        core::Spec("m", "landmarks nearer than this to their anchor camera are removed").Min(1e-3));
    v.Field(
        "landmark_max_depth_m", landmark_max_depth_m,
        core::Spec("m", "landmarks farther than this (depth unobservable) are removed").Min(1.0));
    v.Section("global_graph", global_graph,
              "the global graph over every keyframe, solved online on a worker thread");
  }
};

/// Which frontends run and when keyframes are made.
struct EstimatorOptions {
  std::vector<std::string> frontends = {"imu", "gnss"};  ///< Registered names to run.
  double keyframe_min_translation_m = 0.5;  ///< A proposal further than this is accepted, m.
  double keyframe_min_rotation_deg = 5.0;   ///< ... or rotated more than this, deg.
  double keyframe_max_interval_s = 1.0;     ///< ... or older than this; also forced, s.
  double keyframe_min_interval_s = 0.0;     ///< Proposals closer in time are refused, s.
  double initial_position_sigma_m = 1e-3;   ///< Prior of the first keyframe (gauge), m.
  double initial_yaw_sigma_deg = 1e-3;      ///< Prior of its yaw (gauge), deg.
  double initial_tilt_sigma_deg = 2.0;      ///< Prior of its roll/pitch with an IMU, deg.
  double initial_velocity_sigma_mps = 0.1;  ///< Prior of its velocity (IMU), m/s.
  double initial_gyro_bias_sigma = 5e-3;    ///< Prior of its gyro bias (IMU), rad/s.
  /// After a still start, the IMU's own standard error of the bias, if smaller.
  bool gyro_bias_sigma_from_still_start = false;
  double initial_accel_bias_sigma = 0.1;   ///< Prior of its accel bias (IMU), m/s^2.
  double time_offset_prior_sigma_s = 1.0;  ///< Prior width of an estimated clock offset, s.
  double max_stamp_regression_s = 0.0;     ///< Older measurements than the newest are dropped.
  double hold_alignment_after_m = 30.0;    ///< Window holds T_geo_world after this path; 0 never.
  std::string mode = "map";  ///< "map": build a map; "localize": register against `map`.
  std::string map;           ///< The saved map (.fsmap) of mode localize.

  void Visit(core::ConfigVisitor& v) {
    v.Field("frontends", frontends,
            core::Spec(
                "", "frontends to run, by registered name (imu, gnss, lidar, odometry, visual)"));
    v.Field(
        "keyframe_min_translation_m", keyframe_min_translation_m,
        core::Spec("m", "a keyframe proposal is accepted after this much translation").Min(0.0));
    v.Field("keyframe_min_rotation_deg", keyframe_min_rotation_deg,
            core::Spec("deg", "... or this much rotation").Min(0.0));
    v.Field("keyframe_max_interval_s", keyframe_max_interval_s,
            core::Spec("s", "... or this much time; a keyframe is forced after it").Min(1e-3));
    v.Field(
        "keyframe_min_interval_s", keyframe_min_interval_s,
        core::Spec("s", "proposals closer than this to the last keyframe are refused").Min(0.0));
    v.Field("initial_position_sigma_m", initial_position_sigma_m,
            core::Spec("m", "prior on the first keyframe's position (fixes the gauge)").Min(1e-9));
    v.Field("initial_yaw_sigma_deg", initial_yaw_sigma_deg,
            core::Spec("deg", "prior on the first keyframe's heading (fixes the gauge)").Min(1e-9));
    v.Field("initial_tilt_sigma_deg", initial_tilt_sigma_deg,
            core::Spec("deg", "prior on the first keyframe's roll and pitch when an IMU runs")
                .Min(1e-9));
    v.Field("initial_velocity_sigma_mps", initial_velocity_sigma_mps,
            core::Spec("m/s", "prior on the first keyframe's velocity (IMU)").Min(1e-9));
    v.Field("initial_gyro_bias_sigma", initial_gyro_bias_sigma,
            core::Spec("rad/s", "prior on the first keyframe's gyro bias (IMU)").Min(1e-9));
    v.Field("gyro_bias_sigma_from_still_start", gyro_bias_sigma_from_still_start,
            core::Spec("",
                       "after a still start, the gyro bias prior is the IMU's own standard "
                       "error of the still window's mean rate when that is smaller than "
                       "initial_gyro_bias_sigma (docs/LIDAR_CANAL.md)"));
    v.Field("initial_accel_bias_sigma", initial_accel_bias_sigma,
            core::Spec("m/s^2", "prior on the first keyframe's accel bias (IMU)").Min(1e-9));
    v.Field("time_offset_prior_sigma_s", time_offset_prior_sigma_s,
            core::Spec("s", "prior width around the initial GNSS clock offset when estimated")
                .Min(1e-6));
    v.Field("hold_alignment_after_m", hold_alignment_after_m,
            core::Spec("m",
                       "with an IMU (yaw-only GNSS alignment): once the keyframes have "
                       "travelled this far with the alignment in the window, the window holds "
                       "it fixed, so the online world frame stops turning with it; the final "
                       "batch still estimates it (0: never held)")
                .Min(0.0));
    v.Field("max_stamp_regression_s", max_stamp_regression_s,
            core::Spec("s",
                       "measurements older than the newest by more are dropped with a "
                       "warning (0: any older stamp is dropped)")
                .Min(0.0));
    v.Field("mode", mode,
            core::Spec("",
                       "map: build the map as the run goes (what SaveMap and map.fsmap write); "
                       "localize: register against the saved `map` without growing it "
                       "(docs/LOCALIZATION.md)")
                .Choices({"map", "localize"}));
    v.Field("map", map,
            core::Spec("",
                       "the saved map (.fsmap) mode localize registers against; relative "
                       "paths from the working directory"));
  }
};

}  // namespace fieldslam::backends
