// fieldslam map files (io/map_file.hpp): the same map gives the same bytes, a read and a write
// again give the same file, and a file that is not a map, is newer, truncated or corrupt is
// refused naming the section.
#include "io/map_file.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>

#include "core/error.hpp"
#include "io/file_bytes.hpp"

namespace fieldslam {
namespace {

io::SavedMap Example() {
  io::SavedMap map;
  for (int k = 0; k < 5; ++k) {
    io::MapKeyframe f;
    f.id = k;
    f.stamp_ns = 1'700'000'000'000'000'000LL + 100'000'000LL * k;
    f.T_world_body.translation = Eigen::Vector3d(0.1 * k, -0.2 * k, 1.0 / 3.0);
    f.T_world_body.rotation = Eigen::Quaterniond(
        Eigen::AngleAxisd(0.01 * k, Eigen::Vector3d(0.3, 0.4, 0.866).normalized()));
    f.covariance = core::Matrix6d::Identity() * (1e-4 * (k + 1));
    f.covariance(0, 1) = f.covariance(1, 0) = 1e-7;
    map.keyframes.push_back(f);
  }
  map.georeference = io::MapGeoreference{{38.1, -121.5, 12.25}, map.keyframes[3].T_world_body};
  map.other_sections["future_section"] = std::string("\x01\x02\x00\x03", 4);
  return map;
}

std::string ErrorOf(const std::string& bytes) {
  try {
    io::DecodeMap(bytes, "m.fsmap");
  } catch (const core::Error& e) {
    EXPECT_EQ(e.kind(), core::ErrorKind::kInput);
    return e.what();
  }
  return "";
}

// With the mappers' layers (a section sorted after "keyframes").
io::SavedMap WithLayers() {
  io::SavedMap map = Example();
  map.layers = {{"water", "water_path.csv", "s_m,x_m\n0,1\n"},
                {"point_map", "point_map.ply", std::string("ply\0\xff", 5)}};
  return map;
}

TEST(MapFile, RoundTripsBitExactAndWritesTheSameBytesAgain) {
  const io::SavedMap map = WithLayers();
  const std::string bytes = io::EncodeMap(map);
  const io::SavedMap read = io::DecodeMap(bytes, "m.fsmap");
  ASSERT_EQ(read.keyframes.size(), map.keyframes.size());
  for (std::size_t i = 0; i < map.keyframes.size(); ++i) {
    EXPECT_EQ(read.keyframes[i].id, map.keyframes[i].id);
    EXPECT_EQ(read.keyframes[i].stamp_ns, map.keyframes[i].stamp_ns);
    EXPECT_EQ(read.keyframes[i].T_world_body.translation,
              map.keyframes[i].T_world_body.translation);
    EXPECT_EQ(read.keyframes[i].T_world_body.rotation.coeffs(),
              map.keyframes[i].T_world_body.rotation.coeffs());
    EXPECT_EQ(read.keyframes[i].covariance, map.keyframes[i].covariance);
  }
  ASSERT_TRUE(read.georeference);
  EXPECT_EQ(read.georeference->origin.longitude_deg, -121.5);
  EXPECT_EQ(read.other_sections.at("future_section"), map.other_sections.at("future_section"));
  ASSERT_EQ(read.layers.size(), 2u);  // by mapper, then name
  EXPECT_EQ(read.layers[0].mapper, "point_map");
  EXPECT_EQ(read.layers[0].bytes, map.layers[1].bytes);
  EXPECT_EQ(read.layers[1].name, "water_path.csv");
  EXPECT_EQ(io::EncodeMap(read), bytes);
  // Through a file, written atomically.
  const std::string path =
      (std::filesystem::temp_directory_path() / "fieldslam_map_file_test.fsmap").string();
  io::WriteMap(path, read);
  EXPECT_EQ(io::ReadFileBytes(path), bytes);
  std::filesystem::remove(path);
}

TEST(MapFile, ALayerFileNamedWithAFolderIsRefused) {
  for (const std::string name : {"../escape.csv", "a/b.csv", "", ".."}) {
    io::SavedMap map = WithLayers();
    map.layers[0].name = name;
    const std::string e = ErrorOf(io::EncodeMap(map));
    EXPECT_NE(e.find("section 'mapper_layers'"), std::string::npos) << e;
    EXPECT_NE(e.find("not a plain file name"), std::string::npos) << e;
  }
}

TEST(MapFile, RefusesWhatIsNotAMapOrIsNewer) {
  EXPECT_NE(ErrorOf("PLY\nformat ascii").find("not a fieldslam map"), std::string::npos);
  std::string bytes = io::EncodeMap(Example());
  bytes[8] = static_cast<char>(io::kMapFormatVersion + 1);
  EXPECT_NE(ErrorOf(bytes).find("newer than this fieldslam reads"), std::string::npos);
}

TEST(MapFile, ATruncatedFileNamesTheSectionItEndsIn) {
  const std::string bytes = io::EncodeMap(Example());
  // Sections by name: "future_section", "georeference", "keyframes" (the last, the largest).
  EXPECT_NE(ErrorOf(bytes.substr(0, bytes.size() - 10)).find("section 'keyframes' truncated"),
            std::string::npos);
  EXPECT_NE(ErrorOf(bytes.substr(0, 12)).find("header truncated"), std::string::npos);
  for (std::size_t cut = 16; cut < bytes.size(); cut += 97)
    EXPECT_NE(ErrorOf(bytes.substr(0, cut)).find("truncated"), std::string::npos) << cut;
}

TEST(MapFile, AKeyframeCountThatDoesNotFitItsSectionIsRefused) {
  io::SavedMap map;
  map.keyframes.resize(1);
  std::string bytes = io::EncodeMap(map);
  // Header 16 bytes, then the one section "keyframes": name length, name, size, CRC, payload.
  const std::size_t payload = 16 + 4 + 9 + 8 + 4;
  const std::uint64_t huge = (std::uint64_t{1} << 61) + 1;  // wraps n * 360 to 360 + 8
  std::memcpy(&bytes[payload], &huge, sizeof(huge));
  // Recompute the CRC so only the count is wrong.
  const std::string body = bytes.substr(payload);
  const auto crc = static_cast<std::uint32_t>(
      crc32_z(0L, reinterpret_cast<const Bytef*>(body.data()), body.size()));
  std::memcpy(&bytes[payload - 4], &crc, sizeof(crc));
  const std::string error = ErrorOf(bytes);
  EXPECT_NE(error.find("section 'keyframes'"), std::string::npos) << error;
  EXPECT_NE(error.find("declares 2305843009213693953 keyframes"), std::string::npos) << error;
}

TEST(MapFile, AFlippedByteIsAChecksumMismatchOfItsSection) {
  std::string bytes = io::EncodeMap(Example());
  bytes[bytes.size() - 100] ^= 0x10;  // inside the keyframes
  EXPECT_NE(ErrorOf(bytes).find("section 'keyframes': checksum mismatch"), std::string::npos);
  const std::string good = io::EncodeMap(Example());
  EXPECT_NE(ErrorOf(good + "x").find("bytes after the last section"), std::string::npos);
}

}  // namespace
}  // namespace fieldslam
