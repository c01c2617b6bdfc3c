// KITTI velodyne .bin scans (io/kitti_bin_io): packed float32 x y z reflectance.
#include "fuzz_common.hpp"
#include "io/kitti_bin_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  fuzz::ExpectOnlyCoreErrors([&] {
    const auto result = io::ParseKittiBin(fuzz::Bytes(data, size), "fuzz.bin");
    // A parse that succeeded read whole points, none of them non-finite.
    if (result.points_in_file * 16 != size ||
        result.scan.points.size() + result.dropped_non_finite != result.points_in_file)
      std::abort();
  });
  return 0;
}
