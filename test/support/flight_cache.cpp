#include "test/support/flight_cache.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "core/config.hpp"
#include "sim/dataset.hpp"

namespace fieldslam::test {
namespace {

namespace fs = std::filesystem;

/// The file beside each cached flight holding the YAML it was generated from (a hash collision
/// then shows as a mismatch instead of a wrong flight).
constexpr const char* kKeyFile = "flight_key.yaml";

std::uint64_t Fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

/// What the key hashes: the resolved options and the simulator library's build time.
std::string KeyText(const sim::SimOptions& options) {
  sim::SimOptions o = options;
  std::string text = core::WriteYaml(core::VisitOf(o));
  std::error_code ec;
  const auto built = fs::last_write_time(FIELDSLAM_SIM_LIBRARY, ec);
  text += "# simulator library " + std::string(FIELDSLAM_SIM_LIBRARY) + " built at " +
          (ec ? std::string("?") : std::to_string(built.time_since_epoch().count())) + "\n";
  return text;
}

std::string Slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// An exclusive flock on `path` (created), released on destruction.
class FileLock {
 public:
  explicit FileLock(const fs::path& path) {
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
      throw std::runtime_error("flight cache: cannot open " + path.string() + ": " +
                               std::strerror(errno));
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno != EINTR)
        throw std::runtime_error("flight cache: cannot lock " + path.string() + ": " +
                                 std::strerror(errno));
    }
  }
  ~FileLock() {
    ::flock(fd_, LOCK_UN);
    ::close(fd_);
  }
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

std::string FlightCacheDir() {
  const char* env = std::getenv("FIELDSLAM_FLIGHT_CACHE_DIR");
  return env != nullptr && *env != '\0' ? std::string(env) : std::string(FIELDSLAM_FLIGHT_CACHE);
}

std::string FlightKey(const sim::SimOptions& options) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx",
                static_cast<unsigned long long>(Fnv1a(KeyText(options))));
  return hex;
}

std::string CachedFlight(const sim::SimOptions& options, const std::string& what) {
  const std::string key_text = KeyText(options);
  const std::string key = FlightKey(options);
  const fs::path root = FlightCacheDir();
  const fs::path dir = root / key;
  fs::create_directories(root);
  const FileLock lock(root / (key + ".lock"));
  if (fs::exists(dir)) {
    if (Slurp(dir / kKeyFile) != key_text)
      throw std::runtime_error("flight cache: " + dir.string() +
                               " holds another flight (hash collision or a foreign folder)");
    return dir.string();
  }
  // Generated beside its final place and renamed in whole: readers see all of it or nothing.
  const fs::path temp = root / (key + ".tmp-" + std::to_string(::getpid()));
  fs::remove_all(temp);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    sim::GenerateDataset(options, temp.string());
    std::ofstream(temp / kKeyFile, std::ios::binary) << key_text;
    fs::rename(temp, dir);
  } catch (...) {
    std::error_code ec;
    fs::remove_all(temp, ec);
    throw;
  }
  std::printf("flight cache: generated %s%s%s in %.1f s\n", what.c_str(), what.empty() ? "" : " ",
              dir.c_str(),
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return dir.string();
}

std::string CachedFlight(const std::string& sim_config,
                         const std::function<void(sim::SimOptions&)>& adjust) {
  sim::SimOptions o =
      sim::LoadSimOptions(std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/../configs/" + sim_config);
  if (adjust) adjust(o);
  return CachedFlight(o);
}

}  // namespace fieldslam::test
