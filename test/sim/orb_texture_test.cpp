// The rendered textures carry enough detail for ORB features (the visual frontend's input):
// full-size canal frames read back through io, ORB (OpenCV) run on them.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/features2d.hpp>
#include <variant>

#include "io/dataset.hpp"
#include "sim/dataset.hpp"
#include "test/support/data.hpp"

namespace fieldslam::sim {
namespace {

TEST(OrbTexture, CanalFramesGiveSpreadOrbFeatures) {
  SimOptions o;
  o.duration_s = 1.0;
  o.trajectory.still_start_s = 0.0;  // frames in flight (the level start pose gives 7 cells)
  o.canal.length_m = 80.0;
  o.camera.rate_hz = 2.0;
  o.lidar.enabled = false;
  const std::string dir = test::MakeTempDir("sim_orb");
  GenerateDataset(o, dir);
  io::DatasetOptions read;
  read.imu = false;
  read.gnss = false;
  auto source = io::OpenDataset(dir, read);
  auto orb = cv::ORB::create(1000);
  int frames = 0;
  while (auto m = source->Next()) {
    const auto* f = std::get_if<std::shared_ptr<const core::StereoFrame>>(&*m);
    if (f == nullptr) continue;
    ++frames;
    for (const core::ImageU8* img : {&(*f)->left, &(*f)->right}) {
      const cv::Mat mat(img->height, img->width, CV_8UC1,
                        const_cast<std::uint8_t*>(img->pixels.data()));
      std::vector<cv::KeyPoint> keypoints;
      orb->detect(mat, keypoints);
      // Features spread over the image: count the occupied cells of a 4 x 4 grid.
      bool cells[4][4] = {};
      for (const auto& k : keypoints) {
        cells[std::min(3, static_cast<int>(k.pt.y * 4.0f / static_cast<float>(img->height)))]
             [std::min(3, static_cast<int>(k.pt.x * 4.0f / static_cast<float>(img->width)))] = true;
      }
      int occupied = 0;
      for (const auto& row : cells) {
        for (bool c : row) occupied += c ? 1 : 0;
      }
      std::printf("frame %d: %zu ORB keypoints, %d of 16 grid cells\n", frames, keypoints.size(),
                  occupied);
      EXPECT_GE(keypoints.size(), 300u);
      EXPECT_GE(occupied, 8);
    }
  }
  EXPECT_GE(frames, 2);
}

}  // namespace
}  // namespace fieldslam::sim
