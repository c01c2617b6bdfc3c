# Dataset readers and writers. Sources are globbed because several areas (datasets, point
# clouds, trajectories) live side by side in this one target.
file(GLOB FIELDSLAM_IO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# LZF (binary_compressed PCD) from Debian's liblzf-dev.
find_package(liblzf CONFIG REQUIRED)
# CRC-32 of the map file's sections (map_file.cpp) from Debian's zlib1g-dev.
find_package(ZLIB REQUIRED)
# GeoTIFF (raster_io.cpp) through GDAL, found in cmake/Dependencies.cmake (mappers use it too).
fieldslam_add_library(io SOURCES ${FIELDSLAM_IO_SOURCES})
target_link_libraries(fieldslam_io PUBLIC fieldslam::core
                                   PRIVATE opencv_core opencv_imgproc opencv_imgcodecs liblzf::liblzf
                                           ZLIB::ZLIB GDAL::GDAL yaml-cpp::yaml-cpp
                                           nlohmann_json::nlohmann_json)
