add_library(fieldslam_test_support STATIC
  data.cpp
  euroc_csv.cpp
  jacobian_check.cpp
  imu_simulator.cpp
  manifold_check.cpp)
target_include_directories(fieldslam_test_support PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(fieldslam_test_support PUBLIC
  FIELDSLAM_SHARED_DATA_DIR="${FIELDSLAM_SHARED_DATA_DIR}"
  FIELDSLAM_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}/test")
target_link_libraries(fieldslam_test_support PUBLIC fieldslam::core Ceres::ceres GTest::gtest)
fieldslam_set_warnings(fieldslam_test_support)

# The per-build cache of simulated flights (flight_cache.hpp); the tests that simulate link it
# and require the flight_cache fixture (test/CMakeLists.txt), which empties it per ctest run.
add_library(fieldslam_test_flights STATIC flight_cache.cpp)
target_compile_definitions(fieldslam_test_flights PRIVATE
  FIELDSLAM_FLIGHT_CACHE="${FIELDSLAM_FLIGHT_CACHE_DIR}"
  FIELDSLAM_SIM_LIBRARY="$<TARGET_FILE:fieldslam_sim>")
target_link_libraries(fieldslam_test_flights PUBLIC fieldslam_test_support fieldslam::sim)
fieldslam_set_warnings(fieldslam_test_flights)
