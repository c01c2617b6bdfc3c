// TUM trajectory text in memory (io/trajectory_io ParseTum), then the table as a trajectory.
#include "fuzz_common.hpp"
#include "io/trajectory_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  fuzz::ExpectOnlyCoreErrors([&] {
    const io::TrajectoryTable table = io::ParseTum(fuzz::Bytes(data, size), "fuzz.tum");
    if (table.stamps_s.size() != table.size() || table.lines.size() != table.size()) std::abort();
    table.ToTrajectory();
  });
  return 0;
}
