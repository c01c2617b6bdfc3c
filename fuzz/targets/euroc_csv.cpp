// ASL / EuRoC data.csv files (io/euroc_source, io/asl_streams, io/asl_csv). The first byte picks
// the sensor: imu0 (ns + 6 numbers), gnss0, lidar0, label0, color0 (ns + file name; the files
// named do not exist, so they are skipped with warnings), sonar0 (ns, range, valid).
#include <memory>

#include "core/logger.hpp"
#include "fuzz_common.hpp"
#include "io/asl_streams.hpp"
#include "io/euroc_source.hpp"
#include "io/merged_source.hpp"
#include "io/sonar_stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const auto input = fuzz::Selector(data, size);
  const std::uint8_t selector = input.first;
  const std::string& text = input.second;
  const fuzz::ScratchDir& dir = fuzz::Scratch();
  const std::string csv = dir.Write("data.csv", text);
  const std::string data_dir = dir.PathOf("data");
  auto logger = std::make_shared<core::MemoryLogger>();
  fuzz::ExpectOnlyCoreErrors([&] {
    std::unique_ptr<io::StampedStream> stream;
    switch (selector % 6) {
      case 0:
        stream = io::OpenEurocImuStream(csv, logger);
        break;
      case 1:
        stream = io::OpenAslGnssStream(csv, logger);
        break;
      case 2:
        stream = io::OpenAslLidarStream(csv, data_dir, logger);
        break;
      case 3:
        stream = io::OpenAslLabelStream(csv, data_dir, (selector & 0x80) != 0, logger);
        break;
      case 4:
        stream = io::OpenAslColorStream(csv, data_dir, (selector & 0x80) != 0, logger);
        break;
      default:
        stream = io::OpenAslSonarStream(csv, io::SonarSensor{}, logger);
    }
    std::size_t items = 0;
    while (stream->PeekStamp()) {
      // Every other item is skipped unread, as a windowed source does.
      if (++items % 2 == 0) {
        stream->Skip();
      } else {
        stream->Take();
      }
    }
  });
  return 0;
}
