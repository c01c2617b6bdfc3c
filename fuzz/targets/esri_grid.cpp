// ESRI ASCII grids (io/esri_ascii_grid).
#include "fuzz_common.hpp"
#include "io/esri_ascii_grid.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  fuzz::ExpectOnlyCoreErrors([&] {
    const io::AsciiGrid grid = io::ParseEsriAsciiGrid(fuzz::Bytes(data, size), "fuzz.asc");
    if (grid.values.size() != grid.rows * grid.cols) std::abort();
  });
  return 0;
}
