#include "test/support/data.hpp"

#include <cstdlib>
#include <filesystem>

namespace fieldslam::test {

std::string SharedDataPath(const std::string& relative) {
  // FIELDSLAM_SHARED_DATA_DIR in the environment moves the data (a missing folder shows which
  // tests read it: they skip).
  const char* env = std::getenv("FIELDSLAM_SHARED_DATA_DIR");
  const std::string root =
      env != nullptr && *env != '\0' ? std::string(env) : std::string(FIELDSLAM_SHARED_DATA_DIR);
  return root + "/" + relative;
}

bool HasSharedData(const std::string& relative) {
  return std::filesystem::exists(SharedDataPath(relative));
}

std::string FixturePath(const std::string& relative) {
  return std::string(FIELDSLAM_TEST_SOURCE_DIR) + "/" + relative;
}

bool RunningInCi() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

std::string MakeTempDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string leaf = name;
  if (info != nullptr) leaf += std::string("_") + info->test_suite_name() + "_" + info->name();
  const auto dir = std::filesystem::temp_directory_path() / "fieldslam_test" / leaf;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

}  // namespace fieldslam::test
