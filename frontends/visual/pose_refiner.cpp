#include "frontends/visual/pose_refiner.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <opencv2/calib3d.hpp>

namespace fieldslam::frontends::visual {
namespace {

constexpr int kRounds = 4;
constexpr double kMonoChi2Ratio = 5.991 / 7.815;  // chi2 95 %: 2 dof over 3 dof.

// Whitened residual of one observation at T_cw; false when the point is behind the camera.
struct Linearized {
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 3, 6> J = Eigen::Matrix<double, 3, 6>::Zero();
  Eigen::Matrix3d S_inv = Eigen::Matrix3d::Zero();
  int rows = 2;
  double chi2 = 0.0;
};

bool Linearize(const PoseObservation& o, const Eigen::Matrix3d& R_cw, const Eigen::Vector3d& t_cw,
               const RectifiedCamera& c, Linearized* out) {
  const Eigen::Vector3d p = R_cw * o.p_world + t_cw;
  if (p.z() <= 1e-3) return false;
  const double iz = 1.0 / p.z();
  Eigen::Matrix3d Jp;
  Jp << c.fx * iz, 0.0, -c.fx * p.x() * iz * iz,  //
      0.0, c.fy * iz, -c.fy * p.y() * iz * iz,    //
      c.fx * iz, 0.0, -c.fx * (p.x() - c.baseline_m) * iz * iz;
  out->rows = o.has_right ? 3 : 2;
  out->r << c.fx * p.x() * iz + c.cx - o.pixel.x(), c.fy * p.y() * iz + c.cy - o.pixel.y(),
      o.has_right ? c.fx * (p.x() - c.baseline_m) * iz + c.cx - o.u_right : 0.0;
  Eigen::Matrix<double, 3, 6> Jxi;
  Jxi.leftCols<3>() = -Eigen::Matrix3d::Identity();
  Jxi.rightCols<3>() = core::Hat(p);
  out->J = Jp * Jxi;
  const Eigen::Matrix3d JR = Jp * R_cw;
  Eigen::Matrix3d S = JR * o.covariance * JR.transpose();
  S.diagonal().array() += o.sigma_px * o.sigma_px;
  if (o.has_right) {
    out->S_inv = S.inverse();
  } else {
    out->S_inv.setZero();
    out->S_inv.topLeftCorner<2, 2>() = S.topLeftCorner<2, 2>().inverse();
    out->r.z() = 0.0;
    out->J.row(2).setZero();
  }
  out->chi2 = out->r.dot(out->S_inv * out->r);
  return std::isfinite(out->chi2);
}

double Threshold(const PoseObservation& o, const TrackingOptions& options) {
  return o.has_right ? options.outlier_chi2 : options.outlier_chi2 * kMonoChi2Ratio;
}

// Observations whose left pixel reprojects within the RANSAC threshold at T_world_camera.
int CountInliers(const std::vector<PoseObservation>& observations, const core::SE3& T_wc,
                 const RectifiedCamera& c, const TrackingOptions& options,
                 std::vector<char>* mask) {
  const core::SE3 T_cw = T_wc.Inverse();
  const Eigen::Matrix3d R = T_cw.rotation.toRotationMatrix();
  const double limit2 = options.ransac_threshold_px * options.ransac_threshold_px;
  mask->assign(observations.size(), 0);
  int count = 0;
  for (std::size_t i = 0; i < observations.size(); ++i) {
    const Eigen::Vector3d p = R * observations[i].p_world + T_cw.translation;
    if (p.z() <= 1e-3) continue;
    const Eigen::Vector2d uv(c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy);
    if ((uv - observations[i].pixel).squaredNorm() <= limit2) {
      (*mask)[i] = 1;
      ++count;
    }
  }
  return count;
}

}  // namespace

PoseEstimate RefinePose(const std::vector<PoseObservation>& observations,
                        const core::SE3& T_world_camera, std::vector<char> inlier,
                        const RectifiedCamera& camera, const TrackingOptions& options) {
  PoseEstimate est;
  est.T_world_camera = T_world_camera;
  const std::size_t n = observations.size();
  inlier.resize(n, 1);
  Linearized lin;
  auto cost_at = [&](const core::SE3& T_wc, bool robust) {
    const core::SE3 T_cw = T_wc.Inverse();
    const Eigen::Matrix3d R = T_cw.rotation.toRotationMatrix();
    double cost = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!inlier[i]) continue;
      if (!Linearize(observations[i], R, T_cw.translation, camera, &lin)) {
        cost += options.huber_px * options.huber_px * 4.0;
        continue;
      }
      const double e = std::sqrt(lin.chi2);
      const double k = options.huber_px;
      cost += (robust && e > k) ? 2.0 * k * e - k * k : lin.chi2;
    }
    return cost;
  };

  for (int round = 0; round < kRounds; ++round) {
    const bool robust = round < kRounds - 1;
    double lambda = 1e-4;
    double cost = cost_at(est.T_world_camera, robust);
    for (int it = 0; it < options.refine_iterations; ++it) {
      const core::SE3 T_cw = est.T_world_camera.Inverse();
      const Eigen::Matrix3d R = T_cw.rotation.toRotationMatrix();
      core::Matrix6d H = core::Matrix6d::Zero();
      core::Vector6d g = core::Vector6d::Zero();
      for (std::size_t i = 0; i < n; ++i) {
        if (!inlier[i] || !Linearize(observations[i], R, T_cw.translation, camera, &lin)) continue;
        const double e = std::sqrt(lin.chi2);
        const double w = (robust && e > options.huber_px) ? options.huber_px / e : 1.0;
        const Eigen::Matrix<double, 6, 3> JtS = lin.J.transpose() * lin.S_inv;
        H.noalias() += w * JtS * lin.J;
        g.noalias() += w * JtS * lin.r;
      }
      ++est.iterations;
      bool accepted = false;
      for (int attempt = 0; attempt < 6 && !accepted; ++attempt) {
        core::Matrix6d A = H;
        A.diagonal() *= 1.0 + lambda;
        A.diagonal().array() += 1e-9;
        const core::Vector6d delta = -A.ldlt().solve(g);
        if (!delta.allFinite()) break;
        const core::SE3 candidate = est.T_world_camera * core::ExpSE3(delta);
        const double new_cost = cost_at(candidate, robust);
        if (new_cost <= cost) {
          est.T_world_camera = candidate;
          accepted = delta.squaredNorm() > 1e-14;
          cost = new_cost;
          lambda = std::max(1e-7, lambda * 0.1);
          if (!accepted) break;
        } else {
          lambda *= 10.0;
        }
      }
      if (!accepted) break;
    }
    // Re-classify every match at the current pose.
    const core::SE3 T_cw = est.T_world_camera.Inverse();
    const Eigen::Matrix3d R = T_cw.rotation.toRotationMatrix();
    for (std::size_t i = 0; i < n; ++i) {
      const bool ok = Linearize(observations[i], R, T_cw.translation, camera, &lin) &&
                      lin.chi2 <= Threshold(observations[i], options);
      inlier[i] = ok ? 1 : 0;
    }
  }

  // Information and statistics at the solution, over the final inliers.
  const core::SE3 T_cw = est.T_world_camera.Inverse();
  const Eigen::Matrix3d R = T_cw.rotation.toRotationMatrix();
  double sum_chi2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!inlier[i] || !Linearize(observations[i], R, T_cw.translation, camera, &lin)) continue;
    est.information.noalias() += lin.J.transpose() * lin.S_inv * lin.J;
    sum_chi2 += lin.chi2;
    ++est.inliers;
  }
  est.information = 0.5 * (est.information + est.information.transpose()).eval();
  est.rms_whitened = est.inliers > 0 ? std::sqrt(sum_chi2 / est.inliers) : 0.0;
  est.inlier = std::move(inlier);
  est.ok = est.inliers > 0;
  return est;
}

PoseEstimate EstimatePose(const std::vector<PoseObservation>& observations,
                          const core::SE3& T_world_camera_guess, const RectifiedCamera& camera,
                          const TrackingOptions& options) {
  PoseEstimate failed;
  failed.T_world_camera = T_world_camera_guess;
  if (observations.size() < 6) return failed;
  std::vector<cv::Point3f> object;
  std::vector<cv::Point2f> image;
  object.reserve(observations.size());
  image.reserve(observations.size());
  for (const auto& o : observations) {
    object.emplace_back(static_cast<float>(o.p_world.x()), static_cast<float>(o.p_world.y()),
                        static_cast<float>(o.p_world.z()));
    image.emplace_back(static_cast<float>(o.pixel.x()), static_cast<float>(o.pixel.y()));
  }
  const cv::Mat K = (cv::Mat_<double>(3, 3) << camera.fx, 0.0, camera.cx, 0.0, camera.fy, camera.cy,
                     0.0, 0.0, 1.0);
  const core::SE3 T_cw = T_world_camera_guess.Inverse();
  const Eigen::AngleAxisd aa(T_cw.rotation);
  const Eigen::Vector3d rv = aa.angle() * aa.axis();
  cv::Mat rvec = (cv::Mat_<double>(3, 1) << rv.x(), rv.y(), rv.z());
  cv::Mat tvec =
      (cv::Mat_<double>(3, 1) << T_cw.translation.x(), T_cw.translation.y(), T_cw.translation.z());
  std::vector<int> inliers;
  const bool found =
      cv::solvePnPRansac(object, image, K, cv::noArray(), rvec, tvec, true,
                         options.ransac_iterations, static_cast<float>(options.ransac_threshold_px),
                         options.ransac_confidence, inliers, cv::SOLVEPNP_ITERATIVE);
  // OpenCV's final re-estimate on the inliers can leave the consensus (seen on near-planar,
  // static scenes), so both the RANSAC pose and the prediction are scored here on the left
  // pixels, and the refinement starts from the one with more inliers.
  std::vector<char> mask_predicted, mask_ransac;
  const int count_predicted =
      CountInliers(observations, T_world_camera_guess, camera, options, &mask_predicted);
  core::SE3 T_wc_ransac = T_world_camera_guess;
  int count_ransac = -1;
  if (found && static_cast<int>(inliers.size()) >= 4) {
    const Eigen::Vector3d r(rvec.at<double>(0), rvec.at<double>(1), rvec.at<double>(2));
    const Eigen::Vector3d t(tvec.at<double>(0), tvec.at<double>(1), tvec.at<double>(2));
    T_wc_ransac = core::SE3(core::ExpSO3(r), t).Inverse();
    count_ransac = CountInliers(observations, T_wc_ransac, camera, options, &mask_ransac);
  }
  const bool from_ransac = count_ransac > count_predicted;
  if (std::max(count_ransac, count_predicted) < 4) return failed;
  PoseEstimate est =
      from_ransac ? RefinePose(observations, T_wc_ransac, mask_ransac, camera, options)
                  : RefinePose(observations, T_world_camera_guess, mask_predicted, camera, options);
  est.ransac_inliers = std::max(count_ransac, count_predicted);
  est.started_from_ransac = from_ransac;
  return est;
}

}  // namespace fieldslam::frontends::visual
