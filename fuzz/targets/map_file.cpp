// fieldslam map files (io/map_file DecodeMap), then the map as the estimator reads it and the
// map written again (which must decode). With an odd first byte the section checksums are
// recomputed before decoding, so mutations reach the payload parsers past the CRC check.
#include "io/map_file.hpp"

#include <zlib.h>

#include <cstring>

#include "fuzz_common.hpp"

namespace {

/// Rewrites the CRC-32 of every section whose header lies inside `bytes` (layout in map_file.hpp).
void FixChecksums(std::string& bytes) {
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    return v;
  };
  std::size_t at = 16;
  while (at + 4 <= bytes.size()) {
    const std::size_t name_end = at + 4 + u32(at);
    if (name_end < at || name_end + 12 > bytes.size()) return;
    std::uint64_t size = 0;
    std::memcpy(&size, bytes.data() + name_end, 8);
    const std::size_t payload = name_end + 12;
    if (size > bytes.size() - payload) return;
    const auto crc = static_cast<std::uint32_t>(
        crc32(0L, reinterpret_cast<const Bytef*>(bytes.data() + payload), static_cast<uInt>(size)));
    std::memcpy(bytes.data() + name_end + 8, &crc, 4);
    at = payload + size;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const auto input = fuzz::Selector(data, size);
  std::string bytes = input.second;
  if (input.first & 1) FixChecksums(bytes);
  fuzz::ExpectOnlyCoreErrors([&] {
    const io::SavedMap map = io::DecodeMap(bytes, "fuzz.fsmap");
    io::ToLocalizationMap(map, "fuzz.fsmap");
    const std::string again = io::EncodeMap(map);
    try {
      io::DecodeMap(again, "again.fsmap");
    } catch (const core::Error&) {
      std::abort();  // What this build wrote, it must read.
    }
  });
  return 0;
}
