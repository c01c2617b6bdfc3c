// `--set key=value` overrides (core::ParseOverride), one a line, applied to a small config;
// the loaded config is validated and written (fuzz/targets/config_yaml.cpp checks that what is
// written loads back; left out here, it would cost three quarters of the time of a run).
#include "fuzz_common.hpp"
#include "fuzz_options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fieldslam;
  const std::string text = fuzz::Bytes(data, size);
  std::vector<core::ConfigOverride> overrides;
  std::size_t begin = 0;
  while (begin < text.size() && overrides.size() < 16) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    fuzz::ExpectOnlyCoreErrors(
        [&] { overrides.push_back(core::ParseOverride(text.substr(begin, end - begin))); });
    begin = end + 1;
  }
  static const std::string kBase =
      "dataset:\n  format: kitti\n  kitti: {sequence: '06'}\nfuzz:\n  items:\n    - name: a\n";
  fuzz::ExpectOnlyCoreErrors([&] { fuzz::LoadAndRoundTrip(kBase, overrides, false); });
  return 0;
}
