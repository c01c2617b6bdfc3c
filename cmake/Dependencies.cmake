# All dependencies are Debian 12 packages (scripts/install_deps.sh installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs features2d calib3d)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)  # SHA-256 of a sweep's inputs (apps)
find_package(Threads REQUIRED)
# GeoTIFF exports of raster layers (io/raster_io.cpp); Debian's libgdal-dev ships GDALConfig.cmake.
find_package(GDAL CONFIG REQUIRED)

# Debian 12 ships GeographicLib's CMake module here rather than a config file.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib INTERFACE IMPORTED)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIRS}"
    INTERFACE_LINK_LIBRARIES "${GeographicLib_LIBRARIES}")
endif()

# yaml-cpp 0.7 on Debian exports the plain target name.
if(NOT TARGET yaml-cpp::yaml-cpp)
  add_library(yaml-cpp::yaml-cpp INTERFACE IMPORTED)
  set_target_properties(yaml-cpp::yaml-cpp PROPERTIES INTERFACE_LINK_LIBRARIES yaml-cpp)
endif()

# OctoMap: only the bench comparing a semantic OcTree with mappers/semantic's voxel hash links it
# (bench/mappers/bench_semantic_octomap.cpp); no library does. Debian's liboctomap-dev ships
# octomap-config.cmake; without it that one bench is skipped.
if(FIELDSLAM_BUILD_BENCH)
  find_package(octomap CONFIG QUIET)
endif()
