// The sliding window with inverse-depth stereo landmarks (tight visual coupling):
// synthetic keyframes observing synthetic points through a rectified stereo pair, solved
// keyframe by keyframe in a window of 4 with marginalization, against the batch of all
// keyframes and the truth; and the LandmarkBook's admission rules.
#include <gtest/gtest.h>

#include <random>

#include "backends/factor_builder.hpp"
#include "backends/sliding_window.hpp"

namespace fieldslam::backends {
namespace {

core::StereoCameraModel Camera() {
  core::StereoCameraModel c;
  c.fx = c.fy = 400.0;
  c.cx = 320.0;
  c.cy = 240.0;
  c.baseline_m = 0.3;
  // Body x forward, z up; camera z forward, x right, y down; 0.2 m ahead of the body.
  Eigen::Matrix3d R;
  R << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  c.T_body_camera = core::SE3(Eigen::Quaterniond(R), Eigen::Vector3d(0.2, 0.0, 0.1));
  return c;
}

/// Truth: keyframe k at 1 s intervals, moving 1 m along x with a slow yaw.
core::SE3 TruePose(int k) {
  return core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(0.03 * k, Eigen::Vector3d::UnitZ())),
                   Eigen::Vector3d(1.0 * k, 0.1 * k, 0.02 * k));
}

core::Timestamp Stamp(int k) { return static_cast<core::Timestamp>(k) * 1000000000LL; }

struct Scene {
  std::vector<Eigen::Vector3d> points;  // world
  std::map<std::int64_t, int> anchor;   // landmark -> anchor keyframe
};

Scene MakeScene(int keyframes, std::mt19937& rng) {
  std::uniform_real_distribution<double> along(2.0, keyframes + 12.0), side(-6.0, 6.0),
      up(-2.0, 3.0);
  Scene s;
  for (int i = 0; i < 400; ++i) s.points.emplace_back(along(rng), side(rng), up(rng));
  return s;
}

/// The stereo observation of point i in keyframe k, with pixel noise; nullopt when not seen.
std::optional<Eigen::Vector3d> Observe(const Scene& s, std::size_t i, int k,
                                       const core::StereoCameraModel& c, std::mt19937& rng,
                                       double noise_px) {
  const core::SE3 T_wc = TruePose(k) * c.T_body_camera;
  const Eigen::Vector3d p = T_wc.Inverse() * s.points[i];
  if (p.z() < 1.0 || p.z() > 25.0) return std::nullopt;
  std::normal_distribution<double> n(0.0, noise_px);
  const Eigen::Vector3d u(c.fx * p.x() / p.z() + c.cx, c.fy * p.y() / p.z() + c.cy,
                          c.fx * (p.x() - c.baseline_m) / p.z() + c.cx);
  if (u(0) < 0 || u(0) > 640 || u(1) < 0 || u(1) > 480) return std::nullopt;
  return u + Eigen::Vector3d(n(rng), n(rng), n(rng));
}

/// Feeds keyframe k's observations of every visible point (anchored at first sight).
std::vector<core::StereoLandmarkObservation> ObservationsAt(Scene& s, int k,
                                                            const core::StereoCameraModel& c,
                                                            std::mt19937& rng) {
  std::vector<core::StereoLandmarkObservation> out;
  for (std::size_t i = 0; i < s.points.size(); ++i) {
    const auto u = Observe(s, i, k, c, rng, 0.5);
    if (!u) continue;
    const auto id = static_cast<std::int64_t>(i);
    core::StereoLandmarkObservation o;
    o.landmark_id = id;
    o.target_ns = Stamp(k);
    o.measured = *u;
    o.sigma_px = 0.5;
    if (!s.anchor.count(id)) s.anchor[id] = k;
    const int a = s.anchor[id];
    const auto ua = Observe(s, i, a, c, rng, 0.0);
    if (!ua) continue;
    o.anchor_ns = Stamp(a);
    o.anchor_bearing = Eigen::Vector2d(((*ua)(0) - c.cx) / c.fx, ((*ua)(1) - c.cy) / c.fy);
    o.initial_inverse_depth = ((*ua)(0) - (*ua)(2)) / (c.fx * c.baseline_m) * 1.05;
    out.push_back(o);
  }
  return out;
}

WindowOptions Options(const std::string& marginalization) {
  WindowOptions o;
  o.window_size = 4;
  o.max_iterations = 20;
  o.max_solver_time_s = 10.0;
  o.compute_covariance = true;
  o.landmark_marginalization = marginalization;
  return o;
}

struct Result {
  std::vector<core::SE3> window;  // each keyframe's pose when it left the window (or at the end)
  std::vector<core::SE3> batch;
};

Result RunScene(const std::string& marginalization) {
  const int K = 10;
  std::mt19937 rng(3);
  Scene scene = MakeScene(K, rng);
  const core::StereoCameraModel cam = Camera();
  const WindowOptions options = Options(marginalization);
  SlidingWindow window(options);
  LandmarkBook book;
  book.SetCamera(cam);
  core::Counters counts;
  std::vector<WindowFactor> archive;
  std::map<int, core::SE3> final_pose;
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < K; ++k) {
    core::NavState s;
    s.stamp_ns = Stamp(k);
    // Initial guess: truth perturbed by 10 cm and 1 deg.
    s.T_world_body =
        TruePose(k) *
        core::SE3(Eigen::Quaterniond(Eigen::AngleAxisd(
                      0.017 * n(rng), Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized())),
                  0.1 * Eigen::Vector3d(n(rng), n(rng), n(rng)));
    if (k == 0) s.T_world_body = TruePose(0);
    window.AddKeyframe(k, s);
    if (k == 0) {
      WindowFactor prior = MakePosePrior(0, TruePose(0), core::Matrix6d::Identity() * 1e8);
      window.AddFactor(prior);
      archive.push_back(prior);
    }
    const auto id_of = [](core::Timestamp t) -> std::optional<std::int64_t> {
      return t / 1000000000LL;
    };
    book.Attach(ObservationsAt(scene, k, cam, rng), id_of, window, options, counts);
    window.Solve();
    book.AfterSolve(window, options, counts);
    while (static_cast<int>(window.size()) > options.window_size) {
      const auto oldest = window.States().front();
      final_pose[static_cast<int>(oldest.first)] = oldest.second.T_world_body;
      window.MarginalizeOldest();
    }
  }
  for (const auto& [id, s] : window.States()) final_pose[static_cast<int>(id)] = s.T_world_body;
  EXPECT_GT(counts.at("landmarks_added"), 100.0);
  Result r;
  WindowOptions batch_options = options;
  batch_options.linear_solver = "sparse_normal_cholesky";
  SlidingWindow batch(batch_options);
  for (int k = 0; k < K; ++k) {
    core::NavState s;
    s.stamp_ns = Stamp(k);
    s.T_world_body = final_pose[k];
    batch.AddKeyframe(k, s);
    r.window.push_back(final_pose[k]);
  }
  for (const WindowFactor& f : archive) batch.AddFactor(f);
  book.AddToBatch(batch);
  EXPECT_TRUE(batch.Solve(50).usable);
  for (const auto& [id, s] : batch.States()) r.batch.push_back(s.T_world_body);
  return r;
}

double WorstError(const std::vector<core::SE3>& a, int K) {
  double worst = 0.0;
  for (int k = 0; k < K; ++k)
    worst = std::max(worst,
                     (a[static_cast<std::size_t>(k)].translation - TruePose(k).translation).norm());
  return worst;
}

TEST(SlidingWindowLandmarks, WindowWithMarginalizedLandmarksTracksTheBatchAndTheTruth) {
  for (const std::string mode : {"marginalize", "drop"}) {
    const Result r = RunScene(mode);
    double window_vs_batch = 0.0;
    for (std::size_t k = 0; k < r.window.size(); ++k)
      window_vs_batch =
          std::max(window_vs_batch, (r.window[k].translation - r.batch[k].translation).norm());
    const double window_err = WorstError(r.window, 10), batch_err = WorstError(r.batch, 10);
    std::printf(
        "synthetic stereo landmarks, window 4 of 10 keyframes, landmarks %s: worst position "
        "error window %.4f m, batch %.4f m, window vs batch %.4f m\n",
        mode.c_str(), window_err, batch_err, window_vs_batch);
    EXPECT_LT(batch_err, 0.05);
    EXPECT_LT(window_err, 0.10);
    EXPECT_LT(window_vs_batch, 0.10);
  }
}

TEST(SlidingWindowLandmarks, LandmarkNeedsTwoKeyframesAndAPositiveDepth) {
  const core::StereoCameraModel cam = Camera();
  WindowOptions options = Options("marginalize");
  SlidingWindow window(options);
  LandmarkBook book;
  book.SetCamera(cam);
  core::Counters counts;
  for (int k = 0; k < 2; ++k) {
    core::NavState s;
    s.stamp_ns = Stamp(k);
    s.T_world_body = TruePose(k);
    window.AddKeyframe(k, s);
  }
  const auto id_of = [](core::Timestamp t) -> std::optional<std::int64_t> {
    if (t % 1000000000LL != 0) return std::nullopt;
    return t / 1000000000LL;
  };
  core::StereoLandmarkObservation anchor;
  anchor.landmark_id = 7;
  anchor.anchor_ns = anchor.target_ns = Stamp(0);
  anchor.anchor_bearing = Eigen::Vector2d(0.1, -0.05);
  anchor.measured = Eigen::Vector3d(360.0, 220.0, 348.0);
  anchor.initial_inverse_depth = 0.1;
  book.Attach({anchor}, id_of, window, options, counts);
  EXPECT_TRUE(window.Landmarks().empty());  // one keyframe only
  core::StereoLandmarkObservation negative = anchor;
  negative.landmark_id = 8;
  negative.initial_inverse_depth = -0.1;
  core::StereoLandmarkObservation nowhere = anchor;
  nowhere.landmark_id = 9;
  nowhere.target_ns = Stamp(1) + 5;  // not a keyframe
  core::StereoLandmarkObservation second = anchor;
  second.target_ns = Stamp(1);
  second.measured = Eigen::Vector3d(330.0, 221.0, 318.0);
  book.Attach({negative, nowhere, second}, id_of, window, options, counts);
  EXPECT_EQ(window.Landmarks().size(), 1u);
  EXPECT_EQ(counts.at("landmark_observations_dropped"), 2.0);
}

}  // namespace
}  // namespace fieldslam::backends
