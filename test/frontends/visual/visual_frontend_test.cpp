// VisualFrontend: the estimator's adapter composes frame motions into keyframe constraints in
// the body frame, with an information that describes their error; bridged pairs give none.
#include "frontends/visual/visual_frontend.hpp"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "io/trajectory_io.hpp"
#include "test/frontends/visual/visual_test_support.hpp"
#include "test/support/data.hpp"
#include "test/support/recording_context.hpp"

namespace fieldslam::frontends::visual {
namespace {

TEST(VisualFrontend, KeyframeConstraintsOnKitti06) {
  FIELDSLAM_REQUIRE_SHARED_DATA("kitti06_stereo/sequences/06");
  auto sequence = test::LoadKitti(fieldslam::test::SharedDataPath("kitti06_stereo"), "06");
  const auto gt = io::ReadKitti(fieldslam::test::SharedDataPath("kitti06_stereo/poses/06.txt"));
  const int w = sequence.frames[0].left.width, h = sequence.frames[0].left.height;
  sequence.frames[20].left = sequence.frames[20].right = {
      w, h, std::vector<std::uint8_t>(static_cast<std::size_t>(w * h), 0)};  // Lost frame.
  // KITTI's body frame is cam0: T_body_camera = identity; a rotated mount tests the frames.
  const core::SE3 T_body_camera(core::ExpSO3(Eigen::Vector3d(0.1, -1.2, 0.3)),
                                Eigen::Vector3d(0.2, -0.1, 0.5));
  VisualFrontend frontend(sequence.calibration, {}, {}, T_body_camera, core::NullLogger());
  fieldslam::test::RecordingContext ctx;  // no motion model, not gravity aligned
  std::map<core::Timestamp, std::size_t> index;
  std::optional<core::Timestamp> last_keyframe;
  for (std::size_t i = 0; i < sequence.frames.size(); ++i) {
    index[sequence.frames[i].stamp_ns] = i;
    const std::size_t before = ctx.proposals.size();
    frontend.Consume(std::make_shared<const core::StereoFrame>(sequence.frames[i]), ctx);
    // The estimator's policy here: a keyframe at every third proposal (and the first frame).
    if (i == 0 || (ctx.proposals.size() > before && ctx.proposals.size() % 3 == 0)) {
      frontend.OnKeyframe(last_keyframe, sequence.frames[i].stamp_ns, ctx);
      last_keyframe = sequence.frames[i].stamp_ns;
    }
  }
  auto truth = [&](core::Timestamp stamp) {
    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    T.topRows<3>() = gt.poses[index.at(stamp)];
    return T_body_camera * core::SE3::FromMatrix(T) * T_body_camera.Inverse();
  };
  std::vector<double> chi2, error_m;
  for (const auto& c : ctx.relative) {
    const core::SE3 truth_rel = truth(c.from_ns).Inverse() * truth(c.to_ns);
    const Eigen::Vector3d dt = c.T_from_to.translation - truth_rel.translation;  // In `from`.
    const Eigen::Vector3d dphi = core::LogSO3(truth_rel.rotation.inverse() * c.T_from_to.rotation);
    core::Vector6d e;
    e << dt, dphi;
    chi2.push_back(e.dot(c.information * e));
    error_m.push_back(dt.norm());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<core::Matrix6d>(c.information).eigenvalues().minCoeff(),
              0.0);
    // No constraint spans the lost frame 20 or the re-initialized frame 21.
    EXPECT_FALSE(index.at(c.from_ns) < 21 && index.at(c.to_ns) >= 20);
  }
  std::sort(chi2.begin(), chi2.end());
  std::sort(error_m.begin(), error_m.end());
  std::printf(
      "%zu keyframe constraints (3 frames each): translation error median %.1f mm, max "
      "%.1f mm; chi2 median %.1f (6 dof: 5.3)\n",
      ctx.relative.size(), 1e3 * error_m[error_m.size() / 2], 1e3 * error_m.back(),
      chi2[chi2.size() / 2]);
  EXPECT_GE(ctx.relative.size(), 14u);
  EXPECT_LT(error_m[error_m.size() / 2], 0.05);
  EXPECT_LT(chi2[chi2.size() / 2], 30.0);
  EXPECT_EQ(ctx.frames.size(), sequence.frames.size());
  EXPECT_EQ(frontend.Diagnostics().at("lost"), 1.0);
}

}  // namespace
}  // namespace fieldslam::frontends::visual
