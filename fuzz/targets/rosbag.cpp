// ROS 1 bags (io/rosbag_io): the topic list, then the poses of every topic listed.
#include "core/logger.hpp"
#include "fuzz_common.hpp"
#include "io/rosbag_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const std::string path = fuzz::Scratch().Write("fuzz.bag", fuzz::Bytes(data, size));
  std::vector<io::BagTopic> topics;
  fuzz::ExpectOnlyCoreErrors([&] { topics = io::ListBagTopics(path); });
  if (topics.empty()) topics.push_back({"/pose", "", 0});
  for (const auto& topic : topics) {
    fuzz::ExpectOnlyCoreErrors(
        [&] { io::ReadBagTrajectory(path, topic.name, std::make_shared<core::MemoryLogger>()); });
  }
  return 0;
}
