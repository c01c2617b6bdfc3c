#include "frontends/visual/stereo_odometry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "core/units.hpp"
#include "frontends/visual/pose_refiner.hpp"

namespace fieldslam::frontends::visual {
namespace {

using Clock = std::chrono::steady_clock;

double MsSince(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

FeatureOptions RightFeatureOptions(FeatureOptions options) {
  options.num_features = static_cast<int>(std::lround(options.num_features * options.right_factor));
  return options;
}

}  // namespace

const char* ToString(TrackingStatus status) {
  switch (status) {
    case TrackingStatus::kInitialized:
      return "initialized";
    case TrackingStatus::kOk:
      return "ok";
    case TrackingStatus::kLost:
      return "lost";
    case TrackingStatus::kReinitialized:
      return "reinitialized";
    case TrackingStatus::kSkipped:
      return "skipped";
  }
  return "skipped";
}

struct StereoOdometry::FrameData {
  RectifiedPair pair;
  ImageFeatures left;
  ImageFeatures right;
  StereoMatches stereo;
};

StereoOdometry::StereoOdometry(const core::StereoCalibration& calibration,
                               const VisualOdometryOptions& options, core::LoggerPtr logger)
    : options_(options),
      logger_(logger ? std::move(logger) : core::NullLogger()),
      rectifier_(calibration),
      extractor_(options.features),
      right_extractor_(RightFeatureOptions(options.features)),
      matcher_(options.stereo, rectifier_.camera(), extractor_),
      map_(options.map) {}

void StereoOdometry::Reset() {
  map_.Clear();
  started_ = false;
  initialized_ = false;
  last_stamp_ns_ = 0;
  T_wr_last_ = core::SE3();
  motion_ = core::SE3();
  motion_dt_s_ = 0.0;
  keyframe_id_ = -1;
  keyframe_reference_ = 0;
}

core::SE3 StereoOdometry::ToOutput(const core::SE3& T_wr) const {
  const core::SE3& T_lr = rectifier_.T_left_rectified();
  return T_lr * T_wr * T_lr.Inverse();
}

core::SE3 StereoOdometry::ToRectified(const core::SE3& T_world_camera) const {
  const core::SE3& T_lr = rectifier_.T_left_rectified();
  return T_lr.Inverse() * T_world_camera * T_lr;
}

core::SE3 StereoOdometry::PredictRectified(core::Timestamp stamp_ns,
                                           const std::optional<core::SE3>& predicted) const {
  if (predicted) return ToRectified(*predicted);
  if (!started_) return core::SE3();
  if (motion_dt_s_ <= 0.0) return T_wr_last_;
  const double dt = 1e-9 * static_cast<double>(stamp_ns - last_stamp_ns_);
  return T_wr_last_ * core::ExpSE3((dt / motion_dt_s_) * core::LogSE3(motion_));
}

VisualOdometryResult StereoOdometry::Track(const core::StereoFrame& frame,
                                           const std::optional<core::SE3>& predicted) {
  const auto t_start = Clock::now();
  VisualOdometryResult result;
  result.stamp_ns = frame.stamp_ns;
  result.frame_index = frame.index;
  result.keyframe_id = keyframe_id_;
  auto& diag = result.diagnostics;

  std::string problem = rectifier_.CheckFrame(frame);
  if (problem.empty() && started_ && frame.stamp_ns <= last_stamp_ns_) {
    problem = "stamp is not after the previous frame's";
  }
  if (!problem.empty()) {
    result.status = TrackingStatus::kSkipped;
    result.note = "skipped: " + problem;
    result.T_world_predicted = ToOutput(PredictRectified(frame.stamp_ns, predicted));
    result.T_world_camera = result.T_world_predicted;
    std::ostringstream s;
    s << "visual: frame " << frame.index << " (stamp " << frame.stamp_ns << " ns) " << result.note;
    logger_->Warn(s.str());
    diag.total_ms = MsSince(t_start);
    return result;
  }

  FrameData data;
  auto t = Clock::now();
  data.pair = rectifier_.Rectify(frame);
  diag.rectify_ms = MsSince(t);
  t = Clock::now();
  data.left = extractor_.Extract(data.pair.left);
  data.right = right_extractor_.Extract(data.pair.right);
  diag.features_ms = MsSince(t);
  t = Clock::now();
  data.stereo = matcher_.Match(data.left, data.right, data.pair.left, data.pair.right);
  diag.stereo_ms = MsSince(t);
  diag.features_left = static_cast<int>(data.left.size());
  diag.features_right = static_cast<int>(data.right.size());
  diag.stereo_matches = data.stereo.count;
  diag.map_landmarks = static_cast<int>(map_.size());

  const core::SE3 T_wr_predicted = PredictRectified(frame.stamp_ns, predicted);
  result.T_world_predicted = ToOutput(T_wr_predicted);
  core::SE3 T_wr = T_wr_predicted;
  core::Matrix6d information = core::Matrix6d::Zero();
  const bool was_started = started_;
  if (!initialized_) {
    if (data.stereo.count >= options_.tracking.min_bootstrap_points) {
      t = Clock::now();
      Bootstrap(data, T_wr, &result);
      diag.map_ms = MsSince(t);
      result.status = was_started ? TrackingStatus::kReinitialized : TrackingStatus::kInitialized;
      initialized_ = true;
      started_ = true;
    } else {
      std::ostringstream s;
      s << "lost: " << data.stereo.count << " stereo points of " << diag.features_left
        << " features, " << options_.tracking.min_bootstrap_points << " needed to start the map";
      result.status = TrackingStatus::kLost;
      result.note = s.str();
    }
  } else {
    t = Clock::now();
    bool tracked = TrackMap(data, T_wr_predicted, &result, &T_wr, &information);
    if (!tracked && predicted && motion_dt_s_ > 0.0) {
      // The caller's prediction failed: retry once from the constant-velocity one (a wrong
      // external prediction should not cost the map; sim forest after a 1 s gap, the IMU
      // prediction 0.2 m behind: 297 matches, 0 RANSAC inliers).
      const std::string failed = result.note;
      result.note.clear();
      tracked = TrackMap(data, PredictRectified(frame.stamp_ns, std::nullopt), &result, &T_wr,
                         &information);
      const auto reason = [](const std::string& n) {
        return n.rfind("lost: ", 0) == 0 ? n.substr(6) : n;
      };
      result.note =
          tracked ? "tracked from the constant-velocity prediction (from the caller's: " +
                        reason(failed) + ")"
                  : failed + "; from the constant-velocity prediction: " + reason(result.note);
      if (tracked) {
        std::ostringstream s;
        s << "visual: frame " << frame.index << " (stamp " << frame.stamp_ns << " ns) "
          << result.note;
        logger_->Info(s.str());
      }
    }
    diag.tracking_ms = MsSince(t);
    if (tracked) {
      result.status = TrackingStatus::kOk;
      t = Clock::now();
      UpdateMap(data, T_wr, &result);
      diag.map_ms = MsSince(t);
    } else {
      result.status = TrackingStatus::kLost;
      map_.Clear();
      initialized_ = false;
      T_wr = T_wr_predicted;
    }
  }

  if (was_started) {
    const double dt = 1e-9 * static_cast<double>(frame.stamp_ns - last_stamp_ns_);
    const core::SE3 T_prev_curr = T_wr_last_.Inverse() * T_wr;
    result.T_prev_curr = ToOutput(T_prev_curr);
    if (result.status == TrackingStatus::kOk) {
      motion_ = T_prev_curr;
      motion_dt_s_ = dt;
      // Right perturbation of the rectified pose -> of the output pose: xi_out = Ad(T_lr) xi.
      const core::Matrix6d Ad_inv = rectifier_.T_left_rectified().Inverse().Adjoint();
      result.information = Ad_inv.transpose() * information * Ad_inv;
    }
    if (dt > options_.max_gap_s && options_.max_gap_s > 0.0) {
      std::ostringstream s;
      s << (result.note.empty() ? "" : "; ") << "gap of " << dt << " s since the previous frame";
      result.note += s.str();
    }
  }
  if (result.status == TrackingStatus::kLost) {
    std::ostringstream s;
    s << "visual: frame " << frame.index << " (stamp " << frame.stamp_ns << " ns) " << result.note
      << "; pose bridged by " << (predicted ? "the caller's prediction" : "constant velocity");
    if (was_started) {
      s << ", " << (T_wr.translation - T_wr_last_.translation).norm()
        << " m from the previous frame";
    }
    logger_->Warn(s.str());
  }
  if (started_) {
    T_wr_last_ = T_wr;
    last_stamp_ns_ = frame.stamp_ns;
  }
  if (keep_features_ && result.status != TrackingStatus::kLost) result.features = FeaturesOf(data);
  ++frame_count_;
  result.T_world_camera = ToOutput(T_wr);
  diag.total_ms = MsSince(t_start);
  return result;
}

StereoFeatures StereoOdometry::FeaturesOf(const FrameData& data) const {
  StereoFeatures out;
  const auto n = static_cast<std::size_t>(data.stereo.count);
  out.descriptors.reserve(n);
  out.points.reserve(n);
  out.pixels.reserve(n);
  out.u_right.reserve(n);
  out.sigma_px.reserve(n);
  for (std::size_t i = 0; i < data.left.size(); ++i) {
    if (!data.stereo.Has(i)) continue;
    const auto& k = data.left.keypoints[i];
    out.descriptors.push_back(data.left.descriptors[i]);
    out.points.push_back(data.stereo.points[i].cast<float>());
    out.pixels.emplace_back(k.pt.x, k.pt.y);
    out.u_right.push_back(static_cast<float>(data.stereo.u_right[i]));
    out.sigma_px.push_back(
        static_cast<float>(options_.tracking.pixel_sigma_px * extractor_.LevelScale(k.octave)));
  }
  return out;
}

StereoObservation StereoOdometry::Observe(const FrameData& data, int feature,
                                          const Landmark& l) const {
  const auto& k = data.left.keypoints[static_cast<std::size_t>(feature)];
  StereoObservation o;
  o.landmark_id = l.id;
  o.anchor_keyframe_id = l.anchor_keyframe_id;
  o.pixel_left = Eigen::Vector2d(k.pt.x, k.pt.y);
  if (data.stereo.Has(static_cast<std::size_t>(feature))) {
    o.u_right = data.stereo.u_right[static_cast<std::size_t>(feature)];
    o.disparity_px = o.pixel_left.x() - o.u_right;
  }
  o.octave = k.octave;
  o.sigma_px = options_.tracking.pixel_sigma_px * extractor_.LevelScale(k.octave);
  o.anchor_bearing = l.anchor_bearing;
  o.anchor_inverse_depth = l.anchor_inverse_depth;
  return o;
}

void StereoOdometry::Bootstrap(const FrameData& data, const core::SE3& T_wr,
                               VisualOdometryResult* result) {
  keyframe_id_ = next_keyframe_id_++;
  keyframe_frame_ = frame_count_;
  T_wr_keyframe_ = T_wr;
  result->is_keyframe = true;
  result->keyframe_id = keyframe_id_;
  const std::vector<char> used(data.left.size(), 0);
  AddLandmarks(data, T_wr, used, result);
  keyframe_reference_ = static_cast<int>(result->observations.size());
}

void StereoOdometry::AddLandmarks(const FrameData& data, const core::SE3& T_wr,
                                  const std::vector<char>& used, VisualOdometryResult* result) {
  const Eigen::Matrix3d R = T_wr.rotation.toRotationMatrix();
  for (std::size_t i = 0; i < data.left.size(); ++i) {
    if (used[i] || !data.stereo.Has(i)) continue;
    const auto& k = data.left.keypoints[i];
    const Eigen::Vector3d& p = data.stereo.points[i];
    const double disparity = k.pt.x - data.stereo.u_right[i];
    const double sigma = options_.tracking.pixel_sigma_px * extractor_.LevelScale(k.octave);
    Landmark l;
    l.p_world = T_wr * p;
    l.covariance = R * TriangulationCovariance(camera(), p, disparity, sigma) * R.transpose();
    l.descriptor = data.left.descriptors[i];
    l.octave = k.octave;
    l.anchor_keyframe_id = keyframe_id_;
    l.q_world_anchor = T_wr.rotation;
    l.anchor_bearing = Eigen::Vector2d(p.x() / p.z(), p.y() / p.z());
    l.anchor_inverse_depth = 1.0 / p.z();
    l.created_frame = l.last_seen_frame = frame_count_;
    l.visible_count = l.found_count = 1;
    l.id = map_.Add(l);
    StereoObservation o = Observe(data, static_cast<int>(i), l);
    o.is_anchor = true;
    result->observations.push_back(o);
  }
}

bool StereoOdometry::TrackMap(const FrameData& data, const core::SE3& T_wr_predicted,
                              VisualOdometryResult* result, core::SE3* T_wr,
                              core::Matrix6d* information) {
  const auto& opt = options_.tracking;
  auto& diag = result->diagnostics;
  const core::SE3 T_cw_predicted = T_wr_predicted.Inverse();
  ProjectionSearch search = SearchByProjection(map_, T_cw_predicted, camera(), data.left,
                                               extractor_, opt.search_radius_px, opt);
  if (static_cast<int>(search.matches.size()) < 3 * opt.min_inliers &&
      opt.wide_radius_px > opt.search_radius_px) {
    search = SearchByProjection(map_, T_cw_predicted, camera(), data.left, extractor_,
                                opt.wide_radius_px, opt);
    diag.wide_search = true;
  }
  diag.projected_landmarks = static_cast<int>(search.visible.size());
  diag.tracked_landmarks = static_cast<int>(search.matches.size());
  std::ostringstream note;
  if (diag.tracked_landmarks < opt.min_inliers) {
    note << "lost: " << diag.tracked_landmarks << " landmarks matched (" << diag.features_left
         << " features, " << diag.projected_landmarks << " landmarks in view), " << opt.min_inliers
         << " needed";
    result->note = note.str();
    return false;
  }
  std::vector<PoseObservation> observations;
  observations.reserve(search.matches.size());
  const auto& landmarks = map_.landmarks();
  for (const MapMatch& m : search.matches) {
    const Landmark& l = landmarks[static_cast<std::size_t>(m.landmark)];
    const auto f = static_cast<std::size_t>(m.feature);
    const auto& k = data.left.keypoints[f];
    PoseObservation o;
    o.p_world = l.p_world;
    o.covariance = l.covariance;
    o.pixel = Eigen::Vector2d(k.pt.x, k.pt.y);
    o.has_right = data.stereo.Has(f);
    o.u_right = o.has_right ? data.stereo.u_right[f] : 0.0;
    o.sigma_px = opt.pixel_sigma_px * extractor_.LevelScale(k.octave);
    observations.push_back(o);
  }
  const PoseEstimate est = EstimatePose(observations, T_wr_predicted, camera(), opt);
  diag.inliers = est.inliers;
  diag.inlier_ratio = static_cast<double>(est.inliers) / diag.tracked_landmarks;
  diag.refine_iterations = est.iterations;
  diag.final_rms_px = est.rms_whitened;
  const double jump = (est.T_world_camera.translation - T_wr_predicted.translation).norm();
  if (!est.ok || est.inliers < opt.min_inliers || diag.inlier_ratio < opt.min_inlier_ratio) {
    note << "lost: " << est.inliers << " inliers of " << diag.tracked_landmarks
         << " matches (PnP-RANSAC " << est.ransac_inliers << "), " << opt.min_inliers
         << " and a ratio of " << opt.min_inlier_ratio << " needed";
    result->note = note.str();
    return false;
  }
  if (opt.max_translation_m > 0.0 && jump > opt.max_translation_m) {
    note << "lost: the pose is " << jump << " m from the prediction (limit "
         << opt.max_translation_m << " m)";
    result->note = note.str();
    return false;
  }
  inlier_matches_.clear();
  for (std::size_t i = 0; i < search.matches.size(); ++i) {
    if (est.inlier[i]) inlier_matches_.push_back(search.matches[i]);
  }
  visible_ = std::move(search.visible);
  *T_wr = est.T_world_camera;
  *information = est.information;
  return true;
}

void StereoOdometry::UpdateMap(const FrameData& data, const core::SE3& T_wr,
                               VisualOdometryResult* result) {
  const auto& mo = options_.map;
  auto& landmarks = map_.landmarks();
  for (int i : visible_) ++landmarks[static_cast<std::size_t>(i)].visible_count;
  std::vector<char> used(data.left.size(), 0);
  const core::SE3 T_cw = T_wr.Inverse();
  std::vector<double> parallax;
  parallax.reserve(inlier_matches_.size());
  for (const MapMatch& m : inlier_matches_) {
    Landmark& l = landmarks[static_cast<std::size_t>(m.landmark)];
    const auto f = static_cast<std::size_t>(m.feature);
    ++l.found_count;
    l.last_seen_frame = frame_count_;
    l.descriptor = data.left.descriptors[f];
    l.octave = data.left.keypoints[f].octave;
    used[f] = 1;
    result->observations.push_back(Observe(data, m.feature, l));
    // Anchor bearing rotated into this frame: where the point would be without translation.
    const Eigen::Vector3d ray =
        T_cw.rotation *
        (l.q_world_anchor * Eigen::Vector3d(l.anchor_bearing.x(), l.anchor_bearing.y(), 1.0));
    if (ray.z() > 1e-6) {
      const Eigen::Vector2d rotated(camera().fx * ray.x() / ray.z() + camera().cx,
                                    camera().fy * ray.y() / ray.z() + camera().cy);
      parallax.push_back((rotated - result->observations.back().pixel_left).norm());
    }
  }
  result->diagnostics.parallax_px = Median(parallax);

  const int tracked = static_cast<int>(inlier_matches_.size());
  const core::SE3 T_kf_curr = T_wr_keyframe_.Inverse() * T_wr;
  const bool keyframe =
      tracked < mo.keyframe_tracked_ratio * keyframe_reference_ ||
      tracked < mo.keyframe_min_tracked ||
      T_kf_curr.translation.norm() > mo.keyframe_translation_m ||
      core::RadToDeg(core::AngleOf(T_kf_curr.rotation)) > mo.keyframe_rotation_deg ||
      frame_count_ - keyframe_frame_ >= mo.keyframe_max_frames;
  if (keyframe) {
    keyframe_id_ = next_keyframe_id_++;
    keyframe_frame_ = frame_count_;
    T_wr_keyframe_ = T_wr;
    result->is_keyframe = true;
    result->keyframe_id = keyframe_id_;
    const Eigen::Matrix3d R = T_wr.rotation.toRotationMatrix();
    const bool fuse_at_prediction = mo.fusion_covariance == "prediction";
    for (const MapMatch& m : inlier_matches_) {
      const auto f = static_cast<std::size_t>(m.feature);
      if (!data.stereo.Has(f)) continue;
      const auto& k = data.left.keypoints[f];
      const double sigma = options_.tracking.pixel_sigma_px * extractor_.LevelScale(k.octave);
      const Eigen::Vector3d& p = data.stereo.points[f];
      // map.fusion_covariance: the measurement's covariance at the landmark's predicted point
      // or at the measured one (see visual_options.hpp).
      const Eigen::Vector3d p_predicted =
          T_cw * landmarks[static_cast<std::size_t>(m.landmark)].p_world;
      const bool use_prediction = fuse_at_prediction && p_predicted.z() > 1e-3;
      const Eigen::Vector3d& p_cov = use_prediction ? p_predicted : p;
      const double d_cov = use_prediction ? camera().fx * camera().baseline_m / p_predicted.z()
                                          : k.pt.x - data.stereo.u_right[f];
      const Eigen::Matrix3d cov =
          R * TriangulationCovariance(camera(), p_cov, d_cov, sigma) * R.transpose();
      map_.Fuse(static_cast<std::size_t>(m.landmark), T_wr * p, cov);
    }
    const std::size_t before = result->observations.size();
    AddLandmarks(data, T_wr, used, result);
    keyframe_reference_ = tracked + static_cast<int>(result->observations.size() - before);
  }
  map_.Cull(frame_count_);
}

}  // namespace fieldslam::frontends::visual
