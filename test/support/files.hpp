#pragma once
/// Small file and error helpers shared by the tests.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "core/error.hpp"

namespace fieldslam::test {

/// The whole file as bytes ("" when it cannot be opened).
inline std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Writes `bytes` to `path`, replacing it.
inline void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// Writes `text` to `path`, creating its folders.
inline void WriteText(const std::string& path, const std::string& text) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream out(path, std::ios::binary);
  out << text;
}

/// Removes `dir` when the test process ends (generated flights are hundreds of MB each); with
/// FIELDSLAM_KEEP_TEST_DATA set in the environment they are kept for inspection.
inline void RemoveAtExit(const std::string& dir) {
  struct Folders {
    std::vector<std::string> dirs;
    ~Folders() {
      if (std::getenv("FIELDSLAM_KEEP_TEST_DATA") != nullptr) return;
      std::error_code ec;
      for (const std::string& d : dirs) std::filesystem::remove_all(d, ec);
    }
  };
  static Folders folders;
  folders.dirs.push_back(dir);
}

/// Runs `f` and returns the core::Error it throws; records a test failure when it throws none.
template <class F>
core::Error Catch(F f) {
  try {
    f();
  } catch (const core::Error& e) {
    return e;
  }
  ADD_FAILURE() << "expected a core::Error";
  return core::Error(core::ErrorKind::kIo, {}, "none");
}

}  // namespace fieldslam::test
