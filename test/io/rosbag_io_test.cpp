// ROS 1 bag pose topics: evo's example bag (shared data) and small bags built here, one per
// error the reader must name (not a bag, compressed chunk, truncated record, unknown topic).
#include "io/rosbag_io.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>

#include "core/error.hpp"
#include "test/support/data.hpp"
#include "test/support/files.hpp"

namespace fieldslam::io {
namespace {

std::string U32(std::uint32_t v) {
  std::string s(4, '\0');
  for (int b = 0; b < 4; ++b) s[static_cast<std::size_t>(b)] = static_cast<char>(v >> (8 * b));
  return s;
}

std::string Field(const std::string& name, const std::string& value) {
  return U32(static_cast<std::uint32_t>(name.size() + 1 + value.size())) + name + "=" + value;
}

std::string RecordBytes(const std::string& header, const std::string& data) {
  return U32(static_cast<std::uint32_t>(header.size())) + header +
         U32(static_cast<std::uint32_t>(data.size())) + data;
}

std::string F64(double v) {
  std::string s(8, '\0');
  std::memcpy(s.data(), &v, 8);
  return s;
}

/// A geometry_msgs/PoseStamped message body.
std::string PoseStamped(std::uint32_t sec, std::uint32_t nsec, double x, double qw) {
  return U32(0) + U32(sec) + U32(nsec) + U32(3) + "map" + F64(x) + F64(0) + F64(0) + F64(0) +
         F64(0) + F64(0) + F64(qw);
}

/// A bag with one chunk on topic "pose" holding `bodies`.
std::string MakeBag(const std::vector<std::string>& bodies, const std::string& compression,
                    const std::string& type = "geometry_msgs/PoseStamped") {
  std::string chunk =
      RecordBytes(Field("op", "\x07") + Field("conn", U32(0)) + Field("topic", "pose"),
                  Field("topic", "pose") + Field("type", type));
  std::uint32_t t = 0;
  for (const auto& b : bodies) {
    chunk += RecordBytes(
        Field("op", "\x02") + Field("conn", U32(0)) + Field("time", U32(100 + t++) + U32(0)), b);
  }
  return "#ROSBAG V2.0\n" +
         RecordBytes(Field("op", "\x03") + Field("conn_count", U32(1)) +
                         Field("chunk_count", U32(1)) + Field("index_pos", std::string(8, '\0')),
                     std::string(16, ' ')) +
         RecordBytes(Field("op", "\x05") + Field("compression", compression) +
                         Field("size", U32(static_cast<std::uint32_t>(chunk.size()))),
                     chunk);
}

std::string WriteBag(const std::string& name, const std::string& bytes) {
  const std::string path = test::MakeTempDir("rosbag_io") + "/" + name;
  test::WriteBytes(path, bytes);
  return path;
}

TEST(RosbagIo, ReadsPoseStampedWithExactStamps) {
  const std::string path = WriteBag(
      "ok.bag",
      MakeBag({PoseStamped(10, 5, 1.0, 1.0), PoseStamped(11, 999999999, 2.0, 2.0)}, "none"));
  const auto topics = ListBagTopics(path);
  ASSERT_EQ(topics.size(), 1u);
  EXPECT_EQ(topics[0].type, "geometry_msgs/PoseStamped");
  EXPECT_EQ(topics[0].messages, 2u);
  const TrajectoryTable t = ReadBagTrajectory(path, "pose");
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.stamps_ns[0], 10000000005);
  EXPECT_EQ(t.stamps_ns[1], 11999999999);
  EXPECT_DOUBLE_EQ(t.position(1).x(), 2.0);
  EXPECT_EQ(t.renormalized_quaternions, 1u);  // qw = 2 is normalized and counted
  EXPECT_TRUE(t.poses[1].leftCols<3>().isIdentity(1e-15));
}

TEST(RosbagIo, NamesWhatIsWrong) {
  const auto msg = PoseStamped(10, 0, 1.0, 1.0);
  EXPECT_NE(
      test::Catch([&] { ReadBagTrajectory(WriteBag("c.bag", MakeBag({msg}, "bz2")), "pose"); })
          .message()
          .find("compressed with 'bz2'"),
      std::string::npos);
  const core::Error missing =
      test::Catch([&] { ReadBagTrajectory(WriteBag("m.bag", MakeBag({msg}, "none")), "odom"); });
  EXPECT_NE(missing.message().find("its topics: pose (geometry_msgs/PoseStamped)"),
            std::string::npos);
  const core::Error type = test::Catch([&] {
    ReadBagTrajectory(WriteBag("t.bag", MakeBag({msg}, "none", "sensor_msgs/Imu")), "pose");
  });
  EXPECT_NE(type.message().find("sensor_msgs/Imu"), std::string::npos);
  std::string bag = MakeBag({msg}, "none");
  bag.resize(bag.size() - 20);
  const core::Error cut = test::Catch([&] { ReadBagTrajectory(WriteBag("x.bag", bag), "pose"); });
  EXPECT_EQ(cut.kind(), core::ErrorKind::kInput);
  EXPECT_TRUE(cut.location().byte_offset.has_value());
  EXPECT_NE(cut.message().find("truncated"), std::string::npos);
  const core::Error zero = test::Catch([&] {
    ReadBagTrajectory(WriteBag("z.bag", MakeBag({PoseStamped(1, 2, 0, 0)}, "none")), "pose");
  });
  EXPECT_NE(zero.message().find("zero norm"), std::string::npos);
  EXPECT_EQ(zero.location().stamp_ns, 1000000002);
  EXPECT_NE(test::Catch([&] { ReadBagTrajectory(WriteBag("n.bag", "#ROSBAG V1.2\n"), "pose"); })
                .message()
                .find("not a ROS 1 bag"),
            std::string::npos);
}

TEST(RosbagIo, EvoExampleBag) {
  FIELDSLAM_REQUIRE_SHARED_DATA("evo_test/ROS_example.bag");
  const std::string path = test::SharedDataPath("evo_test/ROS_example.bag");
  const auto topics = ListBagTopics(path);
  ASSERT_EQ(topics.size(), 3u);
  EXPECT_EQ(topics[0].name, "groundtruth");
  EXPECT_EQ(topics[0].messages, 12765u);
  EXPECT_EQ(topics[1].name, "ORB-SLAM");
  EXPECT_EQ(topics[1].messages, 8362u);
  EXPECT_EQ(topics[2].name, "S-PTAM");
  EXPECT_EQ(topics[2].messages, 5439u);
  const TrajectoryTable orb = ReadBagTrajectory(path, "ORB-SLAM");
  EXPECT_EQ(orb.stamps_ns.front(), 1502792579827646017);
  EXPECT_TRUE(orb.poses.front().isApprox(Pose34::Identity(), 0.0));
  EXPECT_NEAR(orb.position(orb.size() - 1).z(), -15.225876808, 1e-12);
}

}  // namespace
}  // namespace fieldslam::io
