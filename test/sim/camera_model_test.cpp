// The colour image rendered beside the grey one (same ray cast), and label corruption.
#include "sim/camera_model.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

namespace fieldslam::sim {
namespace {

// Flat ground with a tree (trunk and crown) and a fuel clump 6 m ahead of the camera.
std::shared_ptr<World> TreeOnGround() {
  auto w = std::make_shared<World>(-30.0, -30.0, 0.25, 241, 241);
  for (int iy = 0; iy < w->ny(); ++iy) {
    for (int ix = 0; ix < w->nx(); ++ix) w->SetNode(ix, iy, 0.0f, kClassGround);
  }
  Primitive trunk;
  trunk.shape = Primitive::Shape::kCylinder;
  trunk.center = Eigen::Vector3d(6.0, 0.0, 2.0);
  trunk.radii = Eigen::Vector3d(0.2, 0.2, 2.0);
  trunk.cls = kClassTrunk;
  w->AddPrimitive(trunk);
  Primitive crown;
  crown.center = Eigen::Vector3d(6.0, 0.0, 4.5);
  crown.radii = Eigen::Vector3d(1.5, 1.5, 2.0);
  crown.cls = kClassCrown;
  w->AddPrimitive(crown);
  Primitive fuel;
  fuel.center = Eigen::Vector3d(4.0, 1.5, 0.2);
  fuel.radii = Eigen::Vector3d(0.6, 0.6, 0.4);
  fuel.cls = kClassFuel;
  w->AddPrimitive(fuel);
  w->Finalize();
  return w;
}

CameraOptions SmallCamera() {
  CameraOptions o;
  o.width = 160;
  o.height = 120;
  o.fx = o.fy = 100.0;
  o.cx = 80.0;
  o.cy = 60.0;
  return o;
}

// Camera 1.5 m above the ground at the origin, looking along +x (camera z = world x,
// camera x = -world y, camera y = -world z).
core::SE3 LookingEast() {
  Eigen::Matrix3d R_world_cam;
  R_world_cam << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return core::SE3(Eigen::Quaterniond(R_world_cam), Eigen::Vector3d(0.0, 0.0, 1.5));
}

TEST(CameraModel, ColorComesFromTheSameRayCastAndLeavesGreyAndLabelsUnchanged) {
  const auto world = TreeOnGround();
  const CameraModel cam(SmallCamera());
  core::ImageU8 gray_a, labels_a, gray_b, labels_b;
  core::ColorImage color;
  cam.Render(*world, LookingEast(), 7, &gray_a, &labels_a);
  cam.Render(*world, LookingEast(), 7, &gray_b, &labels_b, &color, 8);
  EXPECT_TRUE(gray_a.pixels == gray_b.pixels);
  EXPECT_TRUE(labels_a.pixels == labels_b.pixels);
  ASSERT_EQ(color.width, 160);
  ASSERT_EQ(color.height, 120);
  ASSERT_EQ(color.rgb.size(), 3u * 160u * 120u);
  // Sky is blue, the crown green, the ground brownish (red above blue), on average.
  double sum[kNumClasses][3] = {};
  int count[kNumClasses] = {};
  for (std::size_t i = 0; i < labels_b.pixels.size(); ++i) {
    const int c = labels_b.pixels[i];
    ++count[c];
    for (int k = 0; k < 3; ++k) sum[c][k] += color.rgb[3 * i + static_cast<std::size_t>(k)];
  }
  for (int c : {kClassNone, kClassGround, kClassTrunk, kClassCrown, kClassFuel}) {
    ASSERT_GT(count[c], 20) << ClassName(c);
  }
  const auto mean = [&](int c, int k) { return sum[c][k] / count[c]; };
  EXPECT_GT(mean(kClassNone, 2), mean(kClassNone, 0) + 20);
  EXPECT_GT(mean(kClassCrown, 1), mean(kClassCrown, 0));
  EXPECT_GT(mean(kClassCrown, 1), mean(kClassCrown, 2));
  EXPECT_GT(mean(kClassGround, 0), mean(kClassGround, 2));
  // Another colour seed changes the colour noise only.
  core::ColorImage other;
  cam.Render(*world, LookingEast(), 7, &gray_b, &labels_b, &other, 9);
  EXPECT_TRUE(gray_a.pixels == gray_b.pixels);
  EXPECT_FALSE(other.rgb == color.rgb);
}

TEST(CorruptLabels, ChangesTheRequestedFractionToOtherClasses) {
  core::ImageU8 truth;
  truth.width = 400;
  truth.height = 300;
  truth.pixels.resize(400 * 300);
  for (std::size_t i = 0; i < truth.pixels.size(); ++i) {
    truth.pixels[i] = static_cast<std::uint8_t>((i / 7) % kNumClasses);
  }
  core::ImageU8 labels = truth;
  EXPECT_EQ(CorruptLabels(0.0, 3, &labels), 0u);
  EXPECT_TRUE(labels.pixels == truth.pixels);

  const std::size_t changed = CorruptLabels(0.2, 3, &labels);
  std::size_t differ = 0;
  int drawn[kNumClasses] = {};
  for (std::size_t i = 0; i < truth.pixels.size(); ++i) {
    ASSERT_LT(labels.pixels[i], kNumClasses);
    if (labels.pixels[i] != truth.pixels[i]) {
      ++differ;
      ++drawn[labels.pixels[i]];
    }
  }
  const double fraction = static_cast<double>(differ) / static_cast<double>(truth.pixels.size());
  std::printf("label noise 0.2: %.4f of %zu pixels changed\n", fraction, truth.pixels.size());
  EXPECT_EQ(differ, changed);  // every drawn pixel gets another class
  EXPECT_NEAR(fraction, 0.2, 0.01);
  // The new ids are spread uniformly over the classes (each ~1/12 of the changed pixels).
  for (int c = 0; c < kNumClasses; ++c) {
    EXPECT_NEAR(drawn[c] / static_cast<double>(differ), 1.0 / kNumClasses, 0.01) << c;
  }
  // Same seed, same corruption; everything at 1.
  core::ImageU8 again = truth;
  CorruptLabels(0.2, 3, &again);
  EXPECT_TRUE(again.pixels == labels.pixels);
  again = truth;
  EXPECT_EQ(CorruptLabels(1.0, 3, &again), truth.pixels.size());
}

}  // namespace
}  // namespace fieldslam::sim
