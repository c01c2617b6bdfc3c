// mappers/semantic: LiDAR points into the label camera (point_projector.hpp) and their labels
// (keyframe_labeler.hpp, label_source.hpp). A point at known camera coordinates lands on the
// pinhole pixel, or on the hand-computed distorted pixel; points behind the camera, out of range
// or off the image are not visible; a point behind a nearer surface is hidden, one beside it is
// not. A plane of points at 5 m in front of a label image whose left half is fuel and right half
// ground gets the label of its half; pixels of class none label nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

#include "mappers/semantic/class_table.hpp"
#include "mappers/semantic/keyframe_labeler.hpp"
#include "mappers/semantic/label_source.hpp"
#include "mappers/semantic/point_projector.hpp"

namespace fieldslam::mappers::semantic {
namespace {

constexpr int kFuel = 8;
constexpr int kGround = 1;

core::CameraIntrinsics Pinhole() {
  core::CameraIntrinsics k;
  k.fx = 50.0;
  k.fy = 50.0;
  k.cx = 32.0;
  k.cy = 24.0;
  k.width = 64;
  k.height = 48;
  return k;
}

// The range gate and the depth test, spelled out (not the defaults, which are tuned elsewhere).
ProjectionLimits Limits() {
  ProjectionLimits l;
  l.min_range_m = 0.5;
  l.max_range_m = 30.0;
  l.cell_px = 4;
  l.margin_m = 0.3;
  l.margin_rel = 0.03;
  return l;
}

// The indices of the visible points.
std::set<std::uint32_t> VisibleIndices(PointProjector& projector,
                                       const std::vector<Eigen::Vector3f>& points_cam) {
  std::set<std::uint32_t> out;
  for (const ProjectedPoint& q :
       projector.Visible(points_cam, Eigen::Matrix3f::Identity(), Eigen::Vector3f::Zero()))
    out.insert(q.index);
  return out;
}

TEST(SemanticPointProjector, APointLandsOnThePinholePixel) {
  const PointProjector projector(Pinhole(), Limits());
  float u = 0, v = 0;
  // u = fx x / z + cx = 50 * 0.5 / 5 + 32 = 37; v = 50 * -0.3 / 5 + 24 = 21.
  ASSERT_TRUE(projector.Project(Eigen::Vector3f(0.5f, -0.3f, 5.0f), &u, &v));
  EXPECT_NEAR(u, 37.0f, 1e-4f);
  EXPECT_NEAR(v, 21.0f, 1e-4f);
  ASSERT_TRUE(projector.Project(Eigen::Vector3f(0.0f, 0.0f, 5.0f), &u, &v));
  EXPECT_NEAR(u, 32.0f, 1e-5f);
  EXPECT_NEAR(v, 24.0f, 1e-5f);
}

TEST(SemanticPointProjector, RadialTangentialDistortionMovesThePixelAsComputedByHand) {
  core::CameraIntrinsics k = Pinhole();
  k.distortion_model = core::DistortionModel::kRadialTangential;
  k.distortion_coefficients = {-0.2, 0.0, 0.0, 0.0};
  const PointProjector projector(k, Limits());
  float u = 0, v = 0;
  // x = 0.1, y = -0.06, r^2 = 0.0136, 1 + k1 r^2 = 0.99728:
  // u = 50 * 0.099728 + 32 = 36.9864, v = 50 * -0.0598368 + 24 = 21.00816.
  ASSERT_TRUE(projector.Project(Eigen::Vector3f(0.5f, -0.3f, 5.0f), &u, &v));
  EXPECT_NEAR(u, 36.9864f, 1e-3f);
  EXPECT_NEAR(v, 21.00816f, 1e-3f);

  // With tangential terms too (k1 -0.2, k2 0.05, p1 0.01, p2 -0.02): r^2 = 0.0136,
  // radial = 1 - 0.2 * 0.0136 + 0.05 * 0.0136^2 = 0.99729248;
  // xd = 0.1 * radial + 2 p1 x y + p2 (r^2 + 2 x^2) = 0.099729248 - 0.00012 - 0.000672
  //    = 0.098937248;
  // yd = -0.06 * radial + p1 (r^2 + 2 y^2) + 2 p2 x y = -0.0598375488 + 0.000208 + 0.00024
  //    = -0.0593895488.
  k.distortion_coefficients = {-0.2, 0.05, 0.01, -0.02};
  const PointProjector tangential(k, Limits());
  ASSERT_TRUE(tangential.Project(Eigen::Vector3f(0.5f, -0.3f, 5.0f), &u, &v));
  EXPECT_NEAR(u, 50.0f * 0.098937248f + 32.0f, 1e-3f);
  EXPECT_NEAR(v, 50.0f * -0.0593895488f + 24.0f, 1e-3f);
}

TEST(SemanticPointProjector, EquidistantDistortionUsesTheRayAngle) {
  core::CameraIntrinsics k = Pinhole();
  k.distortion_model = core::DistortionModel::kEquidistant;
  k.distortion_coefficients = {0.0, 0.0, 0.0, 0.0};
  const PointProjector projector(k, Limits());
  float u = 0, v = 0;
  // x = 0.4, y = 0: theta = atan(0.4) = 0.380506377, u = 50 * 0.380506377 + 32 = 51.0253.
  ASSERT_TRUE(projector.Project(Eigen::Vector3f(2.0f, 0.0f, 5.0f), &u, &v));
  EXPECT_NEAR(u, 51.0253f, 1e-3f);
  EXPECT_NEAR(v, 24.0f, 1e-4f);
}

TEST(SemanticPointProjector, PointsBehindOutOfRangeOrOffTheImageAreNotVisible) {
  PointProjector projector(Pinhole(), Limits());
  float u = 0, v = 0;
  EXPECT_FALSE(projector.Project(Eigen::Vector3f(0.0f, 0.0f, -5.0f), &u, &v));  // behind
  EXPECT_FALSE(projector.Project(Eigen::Vector3f(5.0f, 0.0f, 5.0f), &u, &v));   // u = 82
  EXPECT_FALSE(projector.Project(Eigen::Vector3f(0.0f, 3.0f, 5.0f), &u, &v));   // v = 54

  const std::vector<Eigen::Vector3f> points = {
      {0.0f, 0.0f, 5.0f},    // 0: in front, in range, in the image
      {0.0f, 0.0f, -5.0f},   // 1: behind the camera
      {0.0f, 0.0f, 40.0f},   // 2: beyond max_range
      {0.0f, 0.0f, 0.3f},    // 3: nearer than min_range
      {5.0f, 0.0f, 5.0f},    // 4: right of the image
      {0.0f, -3.0f, 5.0f},   // 5: above the image
      {8.0f, 5.0f, 28.0f}};  // 6: 29.6 m away, just inside max_range
  EXPECT_EQ(VisibleIndices(projector, points), (std::set<std::uint32_t>{0, 6}));
}

TEST(SemanticPointProjector, APointBehindANearerSurfaceIsHiddenOneBesideItIsNot) {
  PointProjector projector(Pinhole(), Limits());  // cells of 4 px, margin 0.3 m + 3 %
  std::vector<Eigen::Vector3f> points;
  // A patch at 3 m covering pixels u, v in [27, 37] x [19, 29].
  for (int i = -6; i <= 6; ++i)
    for (int j = -6; j <= 6; ++j)
      points.emplace_back(0.05f * static_cast<float>(i), 0.05f * static_cast<float>(j), 3.0f);
  const auto behind = static_cast<std::uint32_t>(points.size());
  points.emplace_back(0.0f, 0.0f, 8.0f);  // pixel (32, 24): behind the patch
  const auto beside = static_cast<std::uint32_t>(points.size());
  points.emplace_back(2.4f, 0.0f, 8.0f);  // pixel (47, 24): two cells right of the patch
  const auto within_margin = static_cast<std::uint32_t>(points.size());
  points.emplace_back(0.02f, 0.02f, 3.2f);  // 0.2 m behind: the same surface, within margin

  const std::set<std::uint32_t> visible = VisibleIndices(projector, points);
  EXPECT_EQ(visible.count(behind), 0u);
  EXPECT_EQ(visible.count(beside), 1u);
  EXPECT_EQ(visible.count(within_margin), 1u);
  for (std::uint32_t i = 0; i < behind; ++i) EXPECT_EQ(visible.count(i), 1u) << "patch " << i;

  // Without the surface, the far point is seen.
  EXPECT_EQ(VisibleIndices(projector, {Eigen::Vector3f(0.0f, 0.0f, 8.0f)}).size(), 1u);
}

// A label image: columns < width / 2 fuel, the rest ground, rows < none_rows none (0).
std::shared_ptr<core::LabelImage> HalvesImage(int width, int height, int none_rows) {
  auto image = std::make_shared<core::LabelImage>();
  image->stamp_ns = 0;
  image->path = "label0/data/0.png";
  image->labels.width = width;
  image->labels.height = height;
  image->labels.pixels.resize(static_cast<std::size_t>(width) * height);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      image->labels.pixels[static_cast<std::size_t>(r) * width + c] =
          static_cast<std::uint8_t>(r < none_rows ? 0 : (c < width / 2 ? kFuel : kGround));
  return image;
}

TEST(SemanticKeyframeLabeler, APlaneGetsTheLabelOfItsHalfAndNonePixelsLabelNothing) {
  core::CameraIntrinsics k = Pinhole();
  k.cx = 31.5;  // the optical axis between columns 31 (fuel) and 32 (ground)
  k.cy = 23.5;
  constexpr float kDepth = 5.05f;
  constexpr int kNoneRows = 8;
  KeyframeLabeler labeler(k, core::SE3::Identity(), Limits(),
                          MakeImageLabelSource(ClassTable::Default(), 0.8));
  // The plane at 5.05 m, 0.1 m apart, never on a pixel boundary: x = 0.05 + 0.1 i.
  std::vector<Eigen::Vector3f> points;
  std::size_t below_none_rows = 0;
  for (int i = -30; i < 30; ++i)
    for (int j = -22; j < 22; ++j) {
      const float x = 0.05f + 0.1f * static_cast<float>(i);
      const float y = 0.05f + 0.1f * static_cast<float>(j);
      points.emplace_back(x, y, kDepth);
      below_none_rows += std::lround(50.0f * y / kDepth + 23.5f) >= kNoneRows;
    }
  core::KeyframeData data;
  data.keyframe_id = 3;
  const core::Measurement image =
      std::shared_ptr<const core::LabelImage>(HalvesImage(64, 48, kNoneRows));
  LabeledPoints out;
  const LabelOutcome r = labeler.Label(data, points, image, Eigen::Matrix3f::Identity(), &out);
  EXPECT_EQ(r.problem, "");
  EXPECT_EQ(r.visible, points.size());
  EXPECT_EQ(r.ids_outside, 0u);
  ASSERT_EQ(out.points.size(), below_none_rows);
  EXPECT_LT(below_none_rows, points.size());  // the none rows cover part of the plane
  EXPECT_EQ(r.labeled, below_none_rows);
  std::size_t fuel = 0;
  for (std::size_t n = 0; n < out.points.size(); ++n) {
    const Eigen::Vector3f& p = out.points[n];
    EXPECT_EQ(static_cast<int>(out.labels[n]), p.x() < 0.0f ? kFuel : kGround)
        << "point " << p.transpose();
    EXPECT_GE(std::lround(50.0f * p.y() / kDepth + 23.5f), kNoneRows) << p.transpose();
    EXPECT_FLOAT_EQ(out.confidences[n], 0.8f);
    fuel += out.labels[n] == kFuel;
  }
  EXPECT_EQ(2 * fuel, out.points.size());  // the halves are the same size
}

}  // namespace
}  // namespace fieldslam::mappers::semantic

namespace fieldslam::mappers::semantic {
namespace {

// The sweep's motion moves the points to the image's time, extrapolated for an image before
// or after the sweep: the LiDAR moves 1 m along x during the 0.1 s sweep (camera = body =
// LiDAR frame, z forward), so a point 5 m ahead seen 50 ms before the stamp sits 0.5 m to the
// right (u = 37), and 50 ms after the sweep 1.5 m to the left (u = 17).
TEST(SemanticKeyframeLabeler, TheSweepMotionIsExtrapolatedToAnImageOutsideTheSweep) {
  const ClassTable table = ClassTable::Default();
  KeyframeLabeler labeler(Pinhole(), core::SE3(), Limits(), MakeImageLabelSource(table, 0.8));
  core::KeyframeData data;
  data.keyframe_id = 0;
  data.stamp_ns = 1'000'000'000;
  data.sweep_knots = {core::SE3(),
                      core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.5, 0, 0)),
                      core::SE3(Eigen::Quaterniond::Identity(), Eigen::Vector3d(1.0, 0, 0))};
  data.sweep_start_s = 0.0;
  data.sweep_duration_s = 0.1;
  const std::vector<Eigen::Vector3f> points = {Eigen::Vector3f(0.0f, 0.0f, 5.0f)};
  const auto image_at = [](core::Timestamp stamp) {
    auto image = std::make_shared<core::LabelImage>();
    image->stamp_ns = stamp;
    image->labels.width = 64;
    image->labels.height = 48;
    image->labels.pixels.resize(64 * 48);
    for (int v = 0; v < 48; ++v)
      for (int u = 0; u < 64; ++u)
        image->labels.pixels[static_cast<std::size_t>(v) * 64 + u] =
            static_cast<std::uint8_t>(u < 20 ? 6 : (u < 35 ? kGround : kFuel));
    return core::Measurement(std::shared_ptr<const core::LabelImage>(std::move(image)));
  };
  LabeledPoints out;
  const auto label_at = [&](core::Timestamp stamp) {
    const LabelOutcome r =
        labeler.Label(data, points, image_at(stamp), Eigen::Matrix3f::Identity(), &out);
    EXPECT_TRUE(r.problem.empty()) << r.problem;
    return out.labels.empty() ? -1 : static_cast<int>(out.labels[0]);
  };
  EXPECT_EQ(label_at(data.stamp_ns), kGround);               // u = 32: no motion at the stamp
  EXPECT_EQ(label_at(data.stamp_ns - 50'000'000), kFuel);    // before the sweep: u = 37
  EXPECT_EQ(label_at(data.stamp_ns + 150'000'000), 6);       // after it: u = 17
  EXPECT_EQ(label_at(data.stamp_ns + 50'000'000), kGround);  // inside it: u = 27
}

}  // namespace
}  // namespace fieldslam::mappers::semantic
