// Position logs (io/position_log): time, x, y, z [, sigma] with any of four separators.
#include "io/position_log.hpp"

#include "core/logger.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const std::string path = fuzz::Scratch().Write("positions.csv", fuzz::Bytes(data, size));
  fuzz::ExpectOnlyCoreErrors(
      [&] { io::ReadPositionLog(path, 0.5, std::make_shared<core::MemoryLogger>()); });
  return 0;
}
