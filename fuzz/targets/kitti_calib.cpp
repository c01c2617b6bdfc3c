// KITTI calib.txt (io/kitti_source): labeled rows of 12 numbers, then the rig built from them.
#include "fuzz_common.hpp"
#include "io/kitti_source.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const std::string path = fuzz::Scratch().Write("calib.txt", fuzz::Bytes(data, size));
  fuzz::ExpectOnlyCoreErrors([&] {
    const io::KittiCalibration calib = io::ReadKittiCalibration(path);
    io::ToRigCalibration(calib, 1241, 376);
  });
  return 0;
}
