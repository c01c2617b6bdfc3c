// PLY point clouds (io/ply_io): ascii and binary of either endianness. The first byte picks the
// per-point time unit.
#include "fuzz_common.hpp"
#include "io/ply_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const auto input = fuzz::Selector(data, size);
  const std::uint8_t selector = input.first;
  const std::string& bytes = input.second;
  io::PointCloudReadOptions options;
  options.time_unit = static_cast<io::PointTimeUnit>(selector % 4);
  fuzz::ExpectOnlyCoreErrors([&] {
    const auto result = io::ParsePly(bytes, "fuzz.ply", options);
    if (result.scan.points.size() + result.dropped_non_finite != result.points_in_file)
      std::abort();
  });
  return 0;
}
