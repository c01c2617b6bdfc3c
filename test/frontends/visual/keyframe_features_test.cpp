// The saved map's stereo features (keyframe_features.hpp): a section decoded and encoded again
// is the same bytes; a truncated, over-declared or non-finite one is refused naming the map,
// the section and the byte; the visual frontend refuses a map without the section.
#include "frontends/visual/keyframe_features.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "core/error.hpp"
#include "frontends/visual/visual_frontend.hpp"
#include "test/frontends/visual/visual_test_support.hpp"

namespace fieldslam::frontends::visual {
namespace {

std::vector<KeyframeFeatures> Two() {
  std::vector<KeyframeFeatures> out(2);
  for (std::size_t k = 0; k < out.size(); ++k) {
    out[k].first = static_cast<core::Timestamp>(100000000 * (k + 1));
    StereoFeatures& f = out[k].second;
    for (int i = 0; i < 3 + static_cast<int>(k); ++i) {
      const auto x = static_cast<float>(i);
      f.descriptors.push_back({0x0123456789abcdefULL * (i + 1), 7ULL * k, ~0ULL, 42ULL});
      f.points.emplace_back(0.5f * x, -0.25f, 4.0f + x);
      f.pixels.emplace_back(100.0f + x, 50.5f);
      f.u_right.push_back(90.0f + x);
      f.sigma_px.push_back(1.2f);
    }
  }
  return out;
}

std::string ErrorOf(const std::string& payload) {
  try {
    DecodeKeyframeFeatures(payload, "map.fsmap");
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
    return e.what();
  }
  return "";
}

TEST(KeyframeFeatures, DecodedAndEncodedAgainIsTheSameBytes) {
  const std::string bytes = EncodeKeyframeFeatures(Two());
  EXPECT_EQ(bytes.size(), 8u + 2 * 12u + 7 * 60u);
  const auto decoded = DecodeKeyframeFeatures(bytes, "map.fsmap");
  ASSERT_EQ(decoded.size(), 2u);
  EXPECT_EQ(decoded[1].first, 200000000);
  EXPECT_EQ(decoded[1].second.size(), 4u);
  EXPECT_EQ(decoded[0].second.descriptors[2], Two()[0].second.descriptors[2]);
  EXPECT_EQ(EncodeKeyframeFeatures(decoded), bytes);
}

TEST(KeyframeFeatures, BadSectionsAreRefusedNamingTheSection) {
  const std::string bytes = EncodeKeyframeFeatures(Two());
  const std::string truncated = ErrorOf(bytes.substr(0, bytes.size() - 5));
  EXPECT_NE(truncated.find("map.fsmap section 'visual_keyframe_features'"), std::string::npos)
      << truncated;
  EXPECT_NE(ErrorOf(bytes + "x").find("bytes after the last keyframe"), std::string::npos);
  std::string huge = bytes;
  const std::uint64_t n = 1ULL << 40;
  std::memcpy(huge.data(), &n, sizeof(n));
  EXPECT_NE(ErrorOf(huge).find("declares"), std::string::npos);
  std::string nan = bytes;
  const float bad = std::nanf("");
  std::memcpy(nan.data() + 8 + 12 + 32, &bad, sizeof(bad));  // the first point's x
  EXPECT_NE(ErrorOf(nan).find("not finite"), std::string::npos) << ErrorOf(nan);
}

TEST(KeyframeFeatures, TheFrontendRefusesAMapWithoutThem) {
  VisualFrontend frontend(test::SmallRig(), {}, {}, core::SE3(), core::NullLogger());
  core::LocalizationMap map;
  map.name = "lidar_only.fsmap";
  map.keyframes.push_back({100000000, core::SE3()});
  map.sections["lidar_keyframe_scans"] = "";
  try {
    frontend.LoadMap(map);
    FAIL() << "loaded";
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("lidar_only.fsmap"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no 'visual_keyframe_features' section"),
              std::string::npos)
        << e.what();
  }
  map.sections["visual_keyframe_features"] = EncodeKeyframeFeatures(Two());
  EXPECT_TRUE(frontend.LoadMap(map));
  // Only the keyframe of the map's keyframes counts.
  EXPECT_EQ(frontend.Diagnostics().ValueOr("map_points", 0.0), 3.0);
  EXPECT_FALSE(frontend.ReadyToStart());  // until found in the map
}

}  // namespace
}  // namespace fieldslam::frontends::visual
