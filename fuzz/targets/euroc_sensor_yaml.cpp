// EuRoC / ASL sensor.yaml (io/euroc_source ReadEurocCalibration). The first byte picks the
// sensor the text is read as: imu0, cam0, cam0 + cam1 (the same file: a stereo rig), lidar0 /
// gnss0 extrinsics, label0 / color0 cameras, a sonar0 (io/sonar_stream ReadSonarSensorYaml).
#include "fuzz_common.hpp"
#include "io/euroc_source.hpp"
#include "io/sonar_stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const auto input = fuzz::Selector(data, size);
  const std::uint8_t selector = input.first;
  const std::string& text = input.second;
  const std::string yaml = fuzz::Scratch().Write("sensor.yaml", text);
  if (selector % 6 == 5) {
    fuzz::ExpectOnlyCoreErrors([&] { io::ReadSonarSensorYaml(yaml); });
    return 0;
  }
  io::EurocLayout layout;
  switch (selector % 6) {
    case 0:
      layout.imu_yaml = yaml;
      break;
    case 1:
      layout.left_yaml = yaml;
      break;
    case 2:
      layout.left_yaml = layout.right_yaml = yaml;
      break;
    case 3:
      layout.lidar_yaml = layout.gnss_yaml = yaml;
      break;
    default:
      layout.left_yaml = layout.labels_yaml = layout.color_yaml = yaml;
  }
  fuzz::ExpectOnlyCoreErrors([&] { io::ReadEurocCalibration(layout); });
  return 0;
}
