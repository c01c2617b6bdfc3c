// KITTI times.txt (io/kitti_source): one stamp in seconds a line, read into the frame clock.
#include "core/logger.hpp"
#include "fuzz_common.hpp"
#include "io/kitti_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  io::KittiLayout layout;
  layout.times_path = fuzz::Scratch().Write("times.txt", fuzz::Bytes(data, size));
  fuzz::ExpectOnlyCoreErrors([&] {
    const io::KittiClock clock = io::ReadKittiClock(layout, 10.0, core::NullLogger());
    const auto n = static_cast<std::int64_t>(clock.times.size());
    for (std::int64_t frame = -1; frame <= n; ++frame) clock.StampOf(frame);
  });
  return 0;
}
