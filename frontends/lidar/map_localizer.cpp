#include "frontends/lidar/map_localizer.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "core/byte_codec.hpp"
#include "core/time.hpp"
#include "core/units.hpp"
#include "frontends/api/frontend.hpp"
#include "frontends/lidar/degeneracy.hpp"
#include "frontends/lidar/voxel_downsample.hpp"

namespace fieldslam::frontends::lidar {

void MapLocalizerOptions::Visit(core::ConfigVisitor& v) {
  v.Field("track_voxel_sizes_m", track_voxel_sizes_m,
          core::Spec("m",
                     "voxel sizes of the registration against the map from the predicted "
                     "pose, coarse first"));
  v.Field("search_voxel_sizes_m", search_voxel_sizes_m,
          core::Spec("m",
                     "voxel sizes of the search for the pose (start, lost track), coarse "
                     "first; hypotheses are scored after the first"));
  v.Field("max_points_per_voxel", max_points_per_voxel,
          core::Spec("", "map points per voxel at most").Range(1, 255));
  v.Field("max_iterations", max_iterations,
          core::Spec("", "ICP steps per stage at most").Range(1, 500));
  v.Field("fit_radius_m", fit_radius_m,
          core::Spec("m", "a scan point within this of the map is an inlier").Min(0.01));
  v.Field("min_inlier_ratio", min_inlier_ratio,
          core::Spec("", "fits with fewer inliers are poor: no map pose goes to the graph")
              .Range(0.0, 1.0));
  v.Field("point_sigma_m", point_sigma_m,
          core::Spec("m", "noise of one point-to-plane residual against the map").Min(1e-4));
  v.Field("information_inflation", information_inflation,
          core::Spec("",
                     "the map pose's information is divided by this (neighbouring "
                     "residuals are correlated, and so are consecutive keyframes' errors "
                     "against the same map)")
              .Min(1.0));
  v.Field("weak_mode_fraction", weak_mode_fraction,
          core::Spec("",
                     "Hessian modes below this fraction of the strongest carry no "
                     "information (a canal's axis)")
              .Range(0.0, 1.0));
  v.Field("yaw_step_deg", yaw_step_deg,
          core::Spec("deg", "spacing of the search's yaw hypotheses").Range(1.0, 360.0));
  v.Field("search_spacing_m", search_spacing_m,
          core::Spec("m", "the global search tries map keyframes this far apart").Min(0.1));
  v.Field("search_source_points", search_source_points,
          core::Spec("", "scan points the search scores its hypotheses on").Min(10));
  v.Field("refine_best", refine_best,
          core::Spec("", "hypotheses the search registers through every stage").Range(1, 100));
  v.Field("lost_after_poor_fits", lost_after_poor_fits,
          core::Spec("",
                     "poor fits in a row after which the track is lost and the global "
                     "search runs")
              .Range(1, 1000));
  v.Field("max_correction_m", max_correction_m,
          core::Spec("m",
                     "a registration from the prediction that moved it farther is poor "
                     "(ICP slid along a direction the map hardly constrains)")
              .Min(0.0));
  v.Field("initial_pose", initial_pose,
          core::Spec("",
                     "where the body starts in the map, [x y z (m) roll pitch yaw (deg)]; "
                     "empty: from a GNSS fix (the map's georeference) or the global "
                     "search over the map's keyframes"));
  v.Field("initial_search_radius_m", initial_search_radius_m,
          core::Spec("m",
                     "also try positions this far around the given start or GNSS fix "
                     "(in the horizontal plane)")
              .Min(0.0));
}

struct MapLocalizer::Stage {
  Stage(double voxel, int max_points) : size(voxel), map(voxel, max_points) {}
  double size;
  VoxelHashMap map;
};

MapLocalizer::MapLocalizer(const core::LocalizationMap& map,
                           const std::vector<std::vector<Eigen::Vector3f>>& scans_body,
                           const MapLocalizerOptions& options)
    : options_(options) {
  std::vector<Eigen::Vector3d> world;
  for (std::size_t i = 0; i < map.keyframes.size() && i < scans_body.size(); ++i) {
    const core::SE3& T = map.keyframes[i].T_world_body;
    keyframes_.push_back(T);
    for (const Eigen::Vector3f& p : scans_body[i]) world.push_back(T * p.cast<double>());
  }
  std::vector<double> sizes = options.track_voxel_sizes_m;
  sizes.insert(sizes.end(), options.search_voxel_sizes_m.begin(),
               options.search_voxel_sizes_m.end());
  std::sort(sizes.begin(), sizes.end());
  sizes.erase(std::unique(sizes.begin(), sizes.end()), sizes.end());
  for (double s : sizes) {
    stages_.push_back(std::make_unique<Stage>(s, options.max_points_per_voxel));
    stages_.back()->map.AddPoints(world);
  }
}

MapLocalizer::~MapLocalizer() = default;

std::vector<const MapLocalizer::Stage*> MapLocalizer::StagesOf(
    const std::vector<double>& sizes) const {
  std::vector<const Stage*> out;
  for (double s : sizes)
    for (const auto& stage : stages_)
      if (stage->size == s) out.push_back(stage.get());
  return out;
}

MapFit MapLocalizer::Refine(const std::vector<Eigen::Vector3d>& points_body, const core::SE3& guess,
                            const std::vector<const Stage*>& stages) const {
  MapFit fit;
  fit.T_world_body = guess;
  if (stages.empty() || points_body.empty()) return fit;
  RegistrationOptions reg;
  reg.max_iterations = options_.max_iterations;
  reg.remap_fraction = options_.weak_mode_fraction;
  RegistrationResult r;
  r.T_target_source = guess;
  std::vector<Eigen::Vector3d> sampled;
  for (const Stage* s : stages) {
    sampled = VoxelDownsample(points_body, 0.5 * s->size);
    const IcpRadii radii{s->size, 0.5 * s->size};
    r = AlignPointsToMap(sampled, s->map, r.T_target_source, radii, reg);
  }
  const Stage& finest = *stages.back();
  FitQuality quality;
  ComputeInformation(sampled, finest.map, IcpRadii{finest.size, 0.5 * finest.size}, reg, &r,
                     options_.fit_radius_m, &quality);
  fit.T_world_body = r.T_target_source;
  fit.inlier_ratio = quality.inlier_ratio;
  fit.rms_residual_m = quality.rms_residual_m;
  fit.good =
      fit.inlier_ratio >= options_.min_inlier_ratio && r.T_target_source.translation.allFinite();
  const double scale =
      1.0 / (options_.point_sigma_m * options_.point_sigma_m * options_.information_inflation);
  const core::Matrix6d H = r.hessian * scale;
  const core::Matrix6d info =
      ProjectOntoModes(H, r.degeneracy.modes, r.degeneracy.well_constrained, 0.0, 0.0);
  for (bool k : r.degeneracy.well_constrained) fit.degenerate_modes += k ? 0 : 1;
  const Eigen::SelfAdjointEigenSolver<core::Matrix6d> eig(H);
  const double weakest = eig.eigenvalues().minCoeff();
  fit.weakest_sigma = fit.degenerate_modes > 0 || weakest <= 0.0
                          ? std::numeric_limits<double>::infinity()
                          : 1.0 / std::sqrt(weakest);
  // Hessian tangent: right perturbation of T_world_body (rho in the body); the prior's
  // translation residual is in the world: B = diag(R_world_body, I).
  core::Matrix6d B = core::Matrix6d::Identity();
  B.topLeftCorner<3, 3>() = fit.T_world_body.rotation.toRotationMatrix();
  fit.information = B * info * B.transpose();
  return fit;
}

MapFit MapLocalizer::Track(const std::vector<Eigen::Vector3d>& points_body,
                           const core::SE3& guess) const {
  MapFit fit = Refine(points_body, guess, StagesOf(options_.track_voxel_sizes_m));
  fit.hypotheses = 1;
  if ((fit.T_world_body.translation - guess.translation).norm() > options_.max_correction_m)
    fit.good = false;
  return fit;
}

MapFit MapLocalizer::Search(const std::vector<Eigen::Vector3d>& points_body,
                            std::vector<core::SE3> guesses) const {
  const std::vector<const Stage*> stages = StagesOf(options_.search_voxel_sizes_m);
  MapFit best;
  if (stages.empty() || points_body.empty()) return best;
  if (guesses.empty()) {
    for (const core::SE3& k : keyframes_) {
      const bool near_one = std::any_of(guesses.begin(), guesses.end(), [&](const core::SE3& g) {
        return (g.translation - k.translation).norm() < options_.search_spacing_m;
      });
      if (!near_one) guesses.push_back(k);
    }
  }
  std::vector<Eigen::Vector3d> subsample;
  const std::size_t stride = std::max<std::size_t>(
      1, points_body.size() / static_cast<std::size_t>(options_.search_source_points));
  for (std::size_t i = 0; i < points_body.size(); i += stride) subsample.push_back(points_body[i]);
  // Score every hypothesis after the two coarsest stages (the coarsest alone ranks a turned
  // pose on a ground plane as well as the right one); register the best through every stage.
  const std::size_t scored = std::min<std::size_t>(2, stages.size());
  RegistrationOptions reg;
  reg.max_iterations = std::min(options_.max_iterations, 15);
  reg.convergence_threshold = 1e-3;
  const int n = std::max(1, static_cast<int>(std::round(360.0 / options_.yaw_step_deg)));
  std::multimap<double, core::SE3, std::greater<double>> ranked;
  for (const core::SE3& g : guesses) {
    for (int k = 0; k < n; ++k) {
      const double yaw = core::DegToRad(options_.yaw_step_deg * k);
      core::SE3 pose = g;
      pose.rotation =
          Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ())) * g.rotation;
      for (std::size_t i = 0; i < scored; ++i) {
        const IcpRadii radii{stages[i]->size, 0.5 * stages[i]->size};
        pose = AlignPointsToMap(subsample, stages[i]->map, pose, radii, reg).T_target_source;
      }
      const Stage& last = *stages[scored - 1];
      ranked.emplace(EvaluateFit(subsample, last.map, pose, 0.25 * last.size).inlier_ratio, pose);
    }
  }
  int refined = 0;
  for (const auto& [score, pose] : ranked) {
    if (refined++ >= options_.refine_best) break;
    MapFit f = Refine(points_body, pose, stages);
    if (refined == 1 || f.inlier_ratio > best.inlier_ratio) best = f;
  }
  best.hypotheses = static_cast<int>(ranked.size());
  return best;
}

core::SE3 MapLocalizer::NearestKeyframe(const Eigen::Vector3d& p_world) const {
  core::SE3 best;
  double d = std::numeric_limits<double>::infinity();
  for (const core::SE3& k : keyframes_) {
    const double dk = (k.translation - p_world).squaredNorm();
    if (dk < d) {
      d = dk;
      best = k;
    }
  }
  return best;
}

std::size_t MapLocalizer::NumPoints() const {
  return stages_.empty() ? 0 : stages_.front()->map.NumPoints();
}

void CheckLocalizerOptions(const MapLocalizerOptions& options) {
  for (const auto& [key, sizes] : {std::pair<const char*, const std::vector<double>*>{
                                       "track_voxel_sizes_m", &options.track_voxel_sizes_m},
                                   {"search_voxel_sizes_m", &options.search_voxel_sizes_m}}) {
    bool ok = !sizes->empty();
    for (std::size_t i = 0; ok && i < sizes->size(); ++i)
      ok = (*sizes)[i] > 0.0 && std::isfinite((*sizes)[i]) &&
           (i == 0 || (*sizes)[i] < (*sizes)[i - 1]);
    if (ok) continue;
    core::ErrorLocation at;
    at.key = std::string("lidar_frontend.localization.") + key;
    throw core::Error(core::ErrorKind::kConfig, at,
                      "needs at least one positive voxel size, coarse first (decreasing)");
  }
}

std::optional<core::SE3> InitialPoseOf(const MapLocalizerOptions& options) {
  return GivenStartPose(options.initial_pose, "lidar_frontend.localization.initial_pose");
}

std::string EncodeKeyframeScans(
    const std::vector<std::pair<core::Timestamp, std::vector<Eigen::Vector3f>>>& scans) {
  core::ByteWriter w;
  w.Put(static_cast<std::uint64_t>(scans.size()));
  for (const auto& [stamp, points] : scans) {
    w.Put(static_cast<std::int64_t>(stamp));
    w.Put(static_cast<std::uint32_t>(points.size()));
    for (const Eigen::Vector3f& p : points)
      for (int i = 0; i < 3; ++i) w.Put(p[i]);
  }
  return w.Take();
}

std::vector<std::pair<core::Timestamp, std::vector<Eigen::Vector3f>>> DecodeKeyframeScans(
    const std::string& payload, const std::string& map_name) {
  core::ByteReader r(payload, map_name + " section 'lidar_keyframe_scans'");
  const auto n = r.Get<std::uint64_t>("the keyframe count");
  // Each keyframe takes at least 12 bytes: an untrusted count cannot reserve more than that.
  if (n > r.left() / 12)
    r.Fail("declares " + std::to_string(n) + " keyframes in " + std::to_string(r.left()) +
           " bytes");
  std::vector<std::pair<core::Timestamp, std::vector<Eigen::Vector3f>>> out(n);
  for (auto& [stamp, points] : out) {
    stamp = r.Get<std::int64_t>("a keyframe's stamp");
    const auto count = r.Get<std::uint32_t>("a keyframe's point count");
    if (count > r.left() / 12)
      r.Fail("a keyframe declares " + std::to_string(count) + " points in " +
             std::to_string(r.left()) + " bytes");
    points.resize(count);
    for (Eigen::Vector3f& p : points) {
      for (int i = 0; i < 3; ++i) p[i] = r.Get<float>("a point");
      // Bounded too: a voxel index must fit its integer (1e7 m is far beyond any map).
      if (!p.allFinite() || p.cwiseAbs().maxCoeff() > 1e7f)
        r.Fail("the keyframe at t=" + core::FormatSeconds(stamp) + " s has a point that is not " +
               "finite or not within 1e7 m");
    }
  }
  if (!r.done()) r.Fail("bytes after the last keyframe");
  return out;
}

}  // namespace fieldslam::frontends::lidar
