#pragma once
/// Where tests find their data: the shared real datasets and the fixtures beside the tests.

#include <gtest/gtest.h>

#include <string>

namespace fieldslam::test {

/// Absolute path of `relative` below ../shared/data (read-only; never write there).
std::string SharedDataPath(const std::string& relative);
/// True when the shared file or folder exists.
bool HasSharedData(const std::string& relative);
/// Absolute path of a fixture below test/ (e.g. "io/fixtures/bad.pcd").
std::string FixturePath(const std::string& relative);
/// True when running under CI (environment CI=true), where missing shared data is a failure.
bool RunningInCi();
/// A fresh empty temporary folder for one test's outputs.
std::string MakeTempDir(const std::string& name);

}  // namespace fieldslam::test

/// Skips the current test when shared data is absent (a user's checkout has no ../shared), but
/// fails it under CI, where the data must be present.
#define FIELDSLAM_REQUIRE_SHARED_DATA(relative)                                                    \
  do {                                                                                             \
    if (!::fieldslam::test::HasSharedData(relative)) {                                             \
      if (::fieldslam::test::RunningInCi()) {                                                      \
        FAIL() << "shared data missing under CI: " << ::fieldslam::test::SharedDataPath(relative); \
      }                                                                                            \
      GTEST_SKIP() << "shared data not present: " << ::fieldslam::test::SharedDataPath(relative);  \
    }                                                                                              \
  } while (0)
