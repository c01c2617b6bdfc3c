cmake_minimum_required(VERSION 3.20)
project(fieldslam VERSION 0.1.0 LANGUAGES CXX)

# Release by default, never over the user's choice.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FIELDSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FIELDSLAM_BUILD_BENCH "Build the benchmarks under bench/" OFF)
option(FIELDSLAM_WERROR "Treat warnings as errors on fieldslam's own targets" ON)

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(CompilerOptions)
include(Dependencies)

# One library target per folder; the target_link_libraries lines in each folder's
# CMakeLists.txt are the dependency graph of docs/ARCHITECTURE.md.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(factors)
add_subdirectory(frontends)
add_subdirectory(backends)
add_subdirectory(mappers)
add_subdirectory(sim)
add_subdirectory(eval)
add_subdirectory(api)
add_subdirectory(apps)
include(Install)

if(FIELDSLAM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

if(FIELDSLAM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
