#include "backends/factor_builder.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <set>

#include "factors/euclidean_prior_factor.hpp"
#include "factors/gnss_alignment_factor.hpp"
#include "factors/imu_factor.hpp"
#include "factors/parameter_layout.hpp"
#include "factors/pose_prior_factor.hpp"
#include "factors/relative_pose_factor.hpp"
#include "factors/stereo_reprojection_factor.hpp"

namespace fieldslam::backends {

namespace {

std::shared_ptr<ceres::LossFunction> LossOf(const WindowOptions& o) {
  if (o.gnss_loss == "huber") return std::make_shared<ceres::HuberLoss>(o.gnss_loss_scale);
  if (o.gnss_loss == "cauchy") return std::make_shared<ceres::CauchyLoss>(o.gnss_loss_scale);
  return nullptr;
}

std::shared_ptr<ceres::LossFunction> LandmarkLossOf(const WindowOptions& o) {
  if (o.landmark_loss == "huber") return std::make_shared<ceres::HuberLoss>(o.landmark_loss_scale);
  if (o.landmark_loss == "cauchy")
    return std::make_shared<ceres::CauchyLoss>(o.landmark_loss_scale);
  return nullptr;
}

}  // namespace

std::shared_ptr<ceres::LossFunction> LoopLossOf(const WindowOptions& o) {
  if (o.loop_loss == "huber") return std::make_shared<ceres::HuberLoss>(o.loop_loss_scale);
  if (o.loop_loss == "cauchy") return std::make_shared<ceres::CauchyLoss>(o.loop_loss_scale);
  return nullptr;
}

std::shared_ptr<ceres::LossFunction> OdometryLossOf(const WindowOptions& o) {
  if (o.odometry_loss == "huber") return std::make_shared<ceres::HuberLoss>(o.odometry_loss_scale);
  if (o.odometry_loss == "cauchy")
    return std::make_shared<ceres::CauchyLoss>(o.odometry_loss_scale);
  return nullptr;
}

namespace {

factors::StereoCamera CameraOf(const core::StereoCameraModel& c) {
  factors::StereoCamera out;
  out.fx = c.fx;
  out.fy = c.fy;
  out.cx = c.cx;
  out.cy = c.cy;
  out.baseline_m = c.baseline_m;
  return out;
}

BlockKey Pose(std::int64_t id) { return {BlockKind::kPose, id}; }
BlockKey SpeedBias(std::int64_t id) { return {BlockKind::kSpeedBias, id}; }
constexpr BlockKey kAlignment{BlockKind::kAlignment, 0};
constexpr BlockKey kTimeOffset{BlockKind::kTimeOffset, 0};
constexpr BlockKey kGeoScale{BlockKind::kGeoScale, 0};

double YawOf(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

}  // namespace

Eigen::MatrixXd SqrtInformation(const Eigen::MatrixXd& information) {
  const Eigen::MatrixXd sym = 0.5 * (information + information.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(sym);
  Eigen::VectorXd s = es.eigenvalues();
  for (Eigen::Index i = 0; i < s.size(); ++i) s(i) = s(i) > 0.0 ? std::sqrt(s(i)) : 0.0;
  return s.asDiagonal() * es.eigenvectors().transpose();
}

WindowFactor MakeRelativePoseFactor(const core::RelativePoseConstraint& c, std::int64_t from_id,
                                    std::int64_t to_id) {
  WindowFactor f;
  const core::Matrix6d S = SqrtInformation(c.information);
  f.cost.reset(factors::RelativePoseFactor::Create(c.T_from_to, S));
  f.blocks = {Pose(from_id), Pose(to_id)};
  f.source = c.source;
  return f;
}

WindowFactor MakeAnchoredRelativePoseFactor(const core::RelativePoseConstraint& c,
                                            const core::SE3& T_world_from, std::int64_t to_id) {
  // With T_world_from held, the relative residual [R_from^T (t_to - t_from) - t_meas; rot] is
  // the prior residual [t_to - t_prior; rot] with its translation rotated by R_from^T.
  core::Matrix6d D = core::Matrix6d::Identity();
  D.topLeftCorner<3, 3>() = T_world_from.rotation.toRotationMatrix();
  const core::Matrix6d information = D * c.information * D.transpose();
  WindowFactor f = MakePosePrior(to_id, T_world_from * c.T_from_to, information);
  f.source = c.source;
  return f;
}

WindowFactor MakeImuFactor(const core::ImuConstraint& c, std::int64_t i, std::int64_t j) {
  WindowFactor f;
  f.cost.reset(factors::ImuFactor::Create(c.preintegrated));
  f.blocks = {Pose(i), SpeedBias(i), Pose(j), SpeedBias(j)};
  f.source = c.source;
  return f;
}

WindowFactor MakeStereoReprojectionFactor(const core::StereoLandmarkObservation& o,
                                          const core::StereoCameraModel& camera,
                                          std::int64_t anchor_id, std::int64_t target_id,
                                          const WindowOptions& options) {
  Eigen::Matrix3d S = Eigen::Matrix3d::Identity() / o.sigma_px;
  Eigen::Vector3d measured = o.measured;
  if (!std::isfinite(measured(2))) {
    S(2, 2) = 0.0;
    measured(2) = measured(0);
  }
  WindowFactor f;
  f.cost.reset(factors::StereoReprojectionFactor::Create(measured, CameraOf(camera), S));
  f.loss = LandmarkLossOf(options);
  f.blocks = {Pose(anchor_id),
              Pose(target_id),
              {BlockKind::kExtrinsics, 0},
              {BlockKind::kLandmark, o.landmark_id}};
  f.source = o.source;
  return f;
}

WindowFactor MakeStereoAnchorFactor(const core::StereoLandmarkObservation& o,
                                    const core::StereoCameraModel& camera,
                                    const WindowOptions& options) {
  WindowFactor f;
  f.cost.reset(factors::StereoAnchorFactor::Create(o.measured, CameraOf(camera),
                                                   Eigen::Matrix3d::Identity() / o.sigma_px));
  f.loss = LandmarkLossOf(options);
  f.blocks = {{BlockKind::kLandmark, o.landmark_id}};
  f.source = o.source;
  return f;
}

std::vector<double> ExtrinsicsValues(const core::StereoCameraModel& camera) {
  const Eigen::Vector3d& t = camera.T_body_camera.translation;
  const Eigen::Quaterniond q = camera.T_body_camera.rotation.normalized();
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
}

void LandmarkBook::Attach(const std::vector<core::StereoLandmarkObservation>& observations,
                          const IdOf& id_of, SlidingWindow& window, const WindowOptions& options,
                          core::Counters& counts) {
  if (observations.empty()) return;
  if (!camera_) {
    counts.Add("landmark_observations_dropped", static_cast<double>(observations.size()));
    return;
  }
  if (!extrinsics_set_) {
    window.SetSharedBlock(BlockKind::kExtrinsics, ExtrinsicsValues(*camera_), true);
    extrinsics_set_ = true;
  }
  const core::StereoCameraModel& cam = *camera_;
  const double min_rho = 1.0 / options.landmark_max_depth_m;
  const double max_rho = 1.0 / options.landmark_min_depth_m;
  std::set<std::int64_t> touched;
  for (const core::StereoLandmarkObservation& in : observations) {
    counts.Add("landmark_observations");
    const auto t = id_of(in.target_ns);
    const bool sane =
        in.measured.head<2>().allFinite() && std::isfinite(in.sigma_px) && in.sigma_px > 0.0;
    if (!t || !sane || !window.Contains(*t)) {
      counts.Add("landmark_observations_dropped");
      continue;
    }
    core::StereoLandmarkObservation o = in;
    auto cur = current_.find(in.landmark_id);
    Track* track = cur == current_.end() ? nullptr : &tracks_.at(cur->second);
    if (track && track->in_window && !window.HasLandmark(cur->second)) track->closed = true;
    if (track && !track->closed && !window.Contains(track->anchor_id)) track->closed = true;
    if (!track || track->closed) {
      // A new landmark block anchored in this keyframe: the frontend's anchor, or (when the
      // previous block left the window) a re-anchoring at this stereo observation.
      Track fresh;
      fresh.anchor_id = *t;
      fresh.frontend_id = in.landmark_id;
      const auto a = id_of(in.anchor_ns);
      if (a && *a == *t && in.anchor_bearing.allFinite()) {
        fresh.bearing = in.anchor_bearing;
        fresh.inverse_depth = in.initial_inverse_depth;
      } else {
        fresh.bearing =
            Eigen::Vector2d((in.measured(0) - cam.cx) / cam.fx, (in.measured(1) - cam.cy) / cam.fy);
        fresh.inverse_depth = (in.measured(0) - in.measured(2)) / (cam.fx * cam.baseline_m);
      }
      if (!(fresh.inverse_depth >= min_rho && fresh.inverse_depth <= max_rho)) {
        counts.Add("landmark_observations_dropped");
        continue;
      }
      if (track) counts.Add("landmarks_reanchored");
      const std::int64_t block = next_block_++;
      current_[in.landmark_id] = block;
      track = &tracks_.emplace(block, std::move(fresh)).first->second;
      cur = current_.find(in.landmark_id);
    }
    const std::int64_t block = cur->second;
    o.landmark_id = block;
    o.anchor_bearing = track->bearing;
    WindowFactor f;
    if (*t == track->anchor_id) {
      if (!std::isfinite(o.measured(2))) continue;
      f = MakeStereoAnchorFactor(o, cam, options);
      track->anchor_observation = o;
    } else {
      f = MakeStereoReprojectionFactor(o, cam, track->anchor_id, *t, options);
      // It must evaluate at the current estimate (point in front of both cameras).
      const core::NavState sa = window.State(track->anchor_id), st = window.State(*t);
      double pa[7], pt[7];
      const Eigen::Vector3d landmark = window.graph().Landmark(block).value_or(track->Initial());
      factors::PackPose(sa.T_world_body, pa);
      factors::PackPose(st.T_world_body, pt);
      const std::vector<double> e = ExtrinsicsValues(cam);
      const double* blocks[] = {pa, pt, e.data(), landmark.data()};
      Eigen::Vector3d r;
      if (!f.cost->Evaluate(blocks, r.data(), nullptr) || !r.allFinite()) {
        counts.Add("landmark_observations_dropped");
        continue;
      }
      track->observations += 1;
    }
    if (track->in_window) window.AddFactor(f);
    track->factors.push_back(std::move(f));
    touched.insert(block);
  }
  for (std::int64_t id : touched) {
    Track& track = tracks_.at(id);
    if (track.in_window || track.observations < 1) continue;
    // Anchor and one more keyframe: the landmark enters with everything collected so far.
    window.AddLandmark(id, track.Initial());
    for (const WindowFactor& f : track.factors) window.AddFactor(f);
    track.in_window = true;
    counts.Add("landmarks_added");
  }
}

void LandmarkBook::AfterSolve(SlidingWindow& window, const WindowOptions& options,
                              core::Counters& counts) {
  if (window.Landmarks().empty()) return;
  std::set<std::int64_t> before;  // landmarks not among them were marginalized
  for (const auto& [id, rho] : window.Landmarks()) before.insert(id);
  std::vector<const ceres::CostFunction*> removed;
  window.PruneLandmarks(options.landmark_outlier_sigma, 1.0 / options.landmark_max_depth_m,
                        1.0 / options.landmark_min_depth_m, &removed);
  const std::set<const ceres::CostFunction*> gone(removed.begin(), removed.end());
  counts.Add("landmark_factors_removed", static_cast<double>(gone.size()));
  const auto& depths = window.Landmarks();
  for (auto& [id, track] : tracks_) {
    if (!track.in_window || track.closed) continue;
    auto d = depths.find(id);
    if (d == depths.end()) {
      track.closed = true;
      if (before.count(id)) {  // removed by the pruning: not in the batch either
        track.pruned = true;
        track.factors.clear();
      }
      continue;
    }
    if (!gone.empty())
      track.factors.erase(
          std::remove_if(track.factors.begin(), track.factors.end(),
                         [&gone](const WindowFactor& f) { return gone.count(f.cost.get()) > 0; }),
          track.factors.end());
  }
}

void LandmarkBook::AddToBatch(SlidingWindow& batch) const {
  if (!camera_) return;
  batch.SetSharedBlock(BlockKind::kExtrinsics, ExtrinsicsValues(*camera_), true);
  std::vector<std::int64_t> landmarks;
  std::vector<WindowFactor> factors;
  BatchFactors(landmarks, factors);
  for (std::int64_t id : landmarks)
    batch.AddLandmark(id, batch.graph().Landmark(id).value_or(tracks_.at(id).Initial()));
  for (WindowFactor& f : factors) batch.AddFactor(std::move(f));
}

void LandmarkBook::BatchFactors(std::vector<std::int64_t>& landmarks,
                                std::vector<WindowFactor>& factors) const {
  if (!camera_) return;
  std::map<std::int64_t, std::int64_t> first;  // frontend landmark id -> its first kept block
  for (const auto& [id, track] : tracks_) {
    if (!track.in_window || track.pruned || track.factors.empty()) continue;
    const auto base = first.emplace(track.frontend_id, id).first;
    if (base->second == id) {
      landmarks.push_back(id);
      factors.insert(factors.end(), track.factors.begin(), track.factors.end());
      continue;
    }
    // A re-anchored block: its observations re-pointed at the first block (the residual does
    // not depend on the anchor's identity: the bearing is part of the block), its own anchor
    // observation a reprojection from the first anchor.
    const Track& to = tracks_.at(base->second);
    const BlockKey landmark{BlockKind::kLandmark, base->second};
    for (const WindowFactor& f : track.factors) {
      if (f.blocks.size() == 1) {
        WindowFactor g = MakeStereoReprojectionFactor(track.anchor_observation, *camera_,
                                                      to.anchor_id, track.anchor_id, {});
        g.loss = f.loss;
        g.blocks[3] = landmark;
        factors.push_back(std::move(g));
        continue;
      }
      WindowFactor g = f;
      g.blocks[0] = Pose(to.anchor_id);
      g.blocks[3] = landmark;
      factors.push_back(std::move(g));
    }
  }
}

namespace {
template <int kAlignSize, bool kScaled>
ceres::CostFunction* PositionCost(const core::PositionConstraint& c, const PositionBracket& b,
                                  const Eigen::Matrix3d& S) {
  if (!b.b) {
    return factors::GnssAtPoseFactor<kAlignSize, kScaled>::Create(c.p_geo, c.p_body_antenna, S);
  }
  const double tau_a_s = static_cast<double>(c.stamp_ns - b.a_ns) * 1e-9;
  const double interval_s = static_cast<double>(b.b_ns - b.a_ns) * 1e-9;
  return factors::GnssInterpolatedFactor<kAlignSize, kScaled>::Create(c.p_geo, c.p_body_antenna, S,
                                                                      tau_a_s, interval_s);
}
}  // namespace

WindowFactor MakePositionFactor(const core::PositionConstraint& c, const PositionBracket& bracket,
                                const frontends::GeoAlignment& a, const WindowOptions& options) {
  WindowFactor f;
  const Eigen::Matrix3d S = c.covariance.llt().matrixL().solve(Eigen::Matrix3d::Identity());
  constexpr int kYaw = factors::kYawAlignmentSize;
  constexpr int kFull = factors::kFullAlignmentSize;
  if (a.yaw_only) {
    f.cost.reset(a.estimate_scale ? PositionCost<kYaw, true>(c, bracket, S)
                                  : PositionCost<kYaw, false>(c, bracket, S));
  } else {
    f.cost.reset(a.estimate_scale ? PositionCost<kFull, true>(c, bracket, S)
                                  : PositionCost<kFull, false>(c, bracket, S));
  }
  if (bracket.b) {
    f.blocks = {Pose(bracket.a), Pose(*bracket.b), kAlignment, kTimeOffset};
  } else {
    f.blocks = {Pose(bracket.a), kAlignment};
  }
  if (a.estimate_scale) f.blocks.push_back(kGeoScale);
  f.loss = LossOf(options);
  f.source = c.source;
  return f;
}

WindowFactor MakePosePrior(std::int64_t id, const core::SE3& T_world_body,
                           const core::Matrix6d& information) {
  WindowFactor f;
  f.cost.reset(factors::PosePriorFactor::Create(T_world_body, SqrtInformation(information)));
  f.blocks = {Pose(id)};
  f.source = "prior";
  return f;
}

WindowFactor MakeSpeedBiasPrior(std::int64_t id, const core::NavState& state,
                                const Eigen::Matrix<double, 9, 1>& sigmas) {
  Eigen::Matrix<double, 9, 1> x;
  x << state.v_world, state.gyro_bias, state.accel_bias;
  Eigen::Matrix<double, 9, 9, Eigen::RowMajor> S =
      Eigen::Matrix<double, 9, 9, Eigen::RowMajor>::Zero();
  for (int i = 0; i < 9; ++i) S(i, i) = 1.0 / sigmas(i);
  WindowFactor f;
  f.cost = std::make_shared<factors::EuclideanPriorFactor<9>>(x, S);
  f.blocks = {SpeedBias(id)};
  f.source = "prior";
  return f;
}

WindowFactor MakeTimeOffsetPrior(double offset_s, double sigma_s) {
  WindowFactor f;
  f.cost = std::make_shared<factors::EuclideanPriorFactor<1>>(
      Eigen::Matrix<double, 1, 1>(offset_s), Eigen::Matrix<double, 1, 1>(1.0 / sigma_s));
  f.blocks = {kTimeOffset};
  f.source = "prior";
  return f;
}

WindowFactor MakeGeoScalePrior(double scale, double sigma) {
  WindowFactor f;
  f.cost = std::make_shared<factors::EuclideanPriorFactor<1>>(
      Eigen::Matrix<double, 1, 1>(scale), Eigen::Matrix<double, 1, 1>(1.0 / sigma));
  f.blocks = {kGeoScale};
  f.source = "prior";
  return f;
}

WindowFactor MakeAlignmentPrior(const frontends::GeoAlignment& a, double translation_sigma_m,
                                double rotation_sigma_rad) {
  WindowFactor f;
  f.blocks = {kAlignment};
  f.source = "prior";
  if (a.yaw_only) {
    Eigen::Matrix<double, 4, 1> x;
    const std::vector<double> v = AlignmentValues(a);
    x << v[0], v[1], v[2], v[3];
    Eigen::Matrix<double, 4, 4, Eigen::RowMajor> S =
        Eigen::Matrix<double, 4, 4, Eigen::RowMajor>::Zero();
    S.diagonal() << Eigen::Vector3d::Constant(1.0 / translation_sigma_m), 1.0 / rotation_sigma_rad;
    f.cost = std::make_shared<factors::EuclideanPriorFactor<4>>(x, S);
  } else {
    core::Matrix6d S = core::Matrix6d::Zero();
    S.diagonal() << Eigen::Vector3d::Constant(1.0 / translation_sigma_m),
        Eigen::Vector3d::Constant(1.0 / rotation_sigma_rad);
    f.cost.reset(factors::PosePriorFactor::Create(a.T_geo_world, S));
  }
  return f;
}

std::vector<double> AlignmentValues(const frontends::GeoAlignment& a) {
  const Eigen::Vector3d& t = a.T_geo_world.translation;
  if (a.yaw_only) return {t.x(), t.y(), t.z(), YawOf(a.T_geo_world.rotation)};
  const Eigen::Quaterniond q = a.T_geo_world.rotation.normalized();
  return {t.x(), t.y(), t.z(), q.x(), q.y(), q.z(), q.w()};
}

core::SE3 AlignmentFromValues(const std::vector<double>& v) {
  const Eigen::Vector3d t(v[0], v[1], v[2]);
  if (v.size() == 4)
    return core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(v[3], Eigen::Vector3d::UnitZ())), t);
  return core::SE3(Eigen::Quaterniond(v[6], v[3], v[4], v[5]).normalized(), t);
}

}  // namespace fieldslam::backends
