// Text point lists (io/xyz_text_io): libpointmatcher csv, CloudCompare xyz/txt. The first byte
// picks the per-point time unit.
#include "fuzz_common.hpp"
#include "io/xyz_text_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const auto input = fuzz::Selector(data, size);
  const std::string path = fuzz::Scratch().Write("cloud.xyz", input.second);
  io::PointCloudReadOptions options;
  options.time_unit = static_cast<io::PointTimeUnit>(input.first % 4);
  fuzz::ExpectOnlyCoreErrors([&] {
    const auto result = io::ReadXyzText(path, options);
    if (result.scan.points.size() + result.dropped_non_finite != result.points_in_file)
      std::abort();
  });
  return 0;
}
