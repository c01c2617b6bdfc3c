// YAML configs (core/config_yaml LoadYamlText) into a root of real and representative options,
// validated, written and loaded back.
#include "fuzz_common.hpp"
#include "fuzz_options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  fuzz::ExpectOnlyCoreErrors([&] { fuzz::LoadAndRoundTrip(fuzz::Bytes(data, size), {}); });
  return 0;
}
