#pragma once
/// What every fuzz target shares: the input as text, a per-process scratch folder for the
/// readers that take a path, and the one exception an input may raise (core::Error).

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>

#include "core/error.hpp"

namespace fieldslam::fuzz {

/// The fuzzer's bytes as a string.
inline std::string Bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// A folder of this process under /dev/shm (RAM, and parallel fuzzers do not collide), removed
/// when the process ends normally.
class ScratchDir {
 public:
  ScratchDir() {
    const std::filesystem::path base =
        std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    path_ = base / ("fieldslam-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  /// Writes `bytes` to `name` inside the folder and returns its path.
  std::string Write(const std::string& name, const std::string& bytes) const {
    const std::filesystem::path p = path_ / name;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p.string();
  }
  /// Path of `name` inside the folder.
  std::string PathOf(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

/// The process's scratch folder.
inline const ScratchDir& Scratch() {
  static const ScratchDir dir;
  return dir;
}

/// Runs `fn`; a core::Error is the expected answer to bad input. Anything else escapes and
/// libFuzzer reports it as a crash (an uncaught exception aborts).
template <class Fn>
void ExpectOnlyCoreErrors(Fn&& fn) {
  try {
    std::forward<Fn>(fn)();
  } catch (const core::Error& e) {
    // The message is part of the contract: format it, so its code runs too.
    const std::string what = e.what();
    // FIELDSLAM_FUZZ_VERBOSE=1 prints it (to see which seeds a reader rejects, and why).
    static const bool verbose = std::getenv("FIELDSLAM_FUZZ_VERBOSE") != nullptr;
    if (verbose) std::fprintf(stderr, "core::Error: %s\n", what.c_str());
  }
}

/// Splits off the first byte as a selector (which variant of a reader to run).
inline std::pair<std::uint8_t, std::string> Selector(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return {0, std::string()};
  return {data[0], Bytes(data + 1, size - 1)};
}

}  // namespace fieldslam::fuzz
