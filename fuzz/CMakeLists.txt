# libFuzzer targets for every parser of io/ and core/ (tracker issue 32, docs/FUZZING.md).
# A project of its own, never part of the product build: configure it with clang into its own
# build folder (scripts/fuzz.sh does: build-fuzz/). It compiles the sources of core/ and io/
# again with the sanitizers and coverage instrumentation, and links the same packages as
# io/CMakeLists.txt and core/CMakeLists.txt.
cmake_minimum_required(VERSION 3.20)
project(fieldslam_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer); use CMAKE_CXX_COMPILER=clang++-14")
endif()

get_filename_component(FIELDSLAM_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
list(APPEND CMAKE_MODULE_PATH "${FIELDSLAM_ROOT}/cmake")
include(Dependencies)
find_package(liblzf CONFIG REQUIRED)
find_package(ZLIB REQUIRED)

# UBSan findings abort like ASan's, so libFuzzer stops on them and keeps the input.
set(FUZZ_SANITIZE -fsanitize=address,undefined -fno-sanitize-recover=undefined
                  -fno-omit-frame-pointer -g -O1)

file(GLOB FUZZ_CORE_SOURCES CONFIGURE_DEPENDS ${FIELDSLAM_ROOT}/core/*.cpp)
file(GLOB FUZZ_IO_SOURCES CONFIGURE_DEPENDS ${FIELDSLAM_ROOT}/io/*.cpp)
add_library(fuzz_fieldslam STATIC ${FUZZ_CORE_SOURCES} ${FUZZ_IO_SOURCES})
target_include_directories(fuzz_fieldslam PUBLIC ${FIELDSLAM_ROOT})
target_compile_options(fuzz_fieldslam PUBLIC ${FUZZ_SANITIZE} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(fuzz_fieldslam PUBLIC -fsanitize=address,undefined)
target_link_libraries(fuzz_fieldslam
  PUBLIC Eigen3::Eigen yaml-cpp::yaml-cpp Threads::Threads GeographicLib::GeographicLib
  PRIVATE opencv_core opencv_imgproc opencv_imgcodecs liblzf::liblzf ZLIB::ZLIB GDAL::GDAL nlohmann_json::nlohmann_json)

# One executable per file in targets/: fuzz_<name>.
file(GLOB FUZZ_TARGETS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/targets/*.cpp)
foreach(src ${FUZZ_TARGETS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(fuzz_${name} ${src})
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${name} PRIVATE fuzz_fieldslam ZLIB::ZLIB)
endforeach()
