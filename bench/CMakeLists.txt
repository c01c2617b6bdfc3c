# Benchmarks: Google Benchmark drivers and end-to-end timing runs, never part of ctest.
# Build with -DFIELDSLAM_BUILD_BENCH=ON; results and the machine go in bench/BENCHMARK.md.
find_package(benchmark REQUIRED)

function(fieldslam_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE
    FIELDSLAM_SHARED_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data"
    FIELDSLAM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  fieldslam_set_warnings(${name})
endfunction()

foreach(area api backends core eval imu lidar loop mappers sim visual)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
