// Classified point clouds (io/labeled_cloud_io ReadLabeledPly): binary PLY, x y z rgb class.
#include "fuzz_common.hpp"
#include "io/labeled_cloud_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const std::string path = fuzz::Scratch().Write("labels.ply", fuzz::Bytes(data, size));
  fuzz::ExpectOnlyCoreErrors([&] {
    const io::LabeledCloud cloud = io::ReadLabeledPly(path);
    if (cloud.classes.size() != cloud.points.size() || cloud.colors.size() != cloud.points.size())
      std::abort();
  });
  return 0;
}
