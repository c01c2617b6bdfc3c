// Trajectory files (io/trajectory_io), read from a file. The first byte picks the reader: TUM,
// KITTI poses, KITTI poses with a times file, EuRoC csv, or the sniffer then its reader. For
// the times file the text is split at the first line "---" (poses above, stamps below).
#include "core/logger.hpp"
#include "fuzz_common.hpp"
#include "io/trajectory_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const auto input = fuzz::Selector(data, size);
  const std::uint8_t selector = input.first;
  const std::string& text = input.second;
  const fuzz::ScratchDir& dir = fuzz::Scratch();
  std::string poses = text, times;
  const std::size_t cut = text.find("\n---\n");
  if (selector % 5 == 2 && cut != std::string::npos) {
    poses = text.substr(0, cut + 1);
    times = text.substr(cut + 5);
  }
  const std::string path = dir.Write("trajectory.txt", poses);
  const std::string times_path = dir.Write("times.txt", times);
  auto logger = std::make_shared<core::MemoryLogger>();
  fuzz::ExpectOnlyCoreErrors([&] {
    io::TrajectoryTable table;
    switch (selector % 5) {
      case 0:
        table = io::ReadTum(path, logger);
        break;
      case 1:
        table = io::ReadKitti(path, "", logger);
        break;
      case 2:
        table = io::ReadKitti(path, times_path, logger);
        break;
      case 3:
        table = io::ReadEuroc(path, logger);
        break;
      default:
        table = io::ReadTrajectory(path, io::SniffTrajectoryFormat(path), logger);
    }
    table.ToTrajectory();
  });
  return 0;
}
