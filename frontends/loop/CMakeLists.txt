# Place recognition and loop-closure checks, independent of any one sensor's frontend: the
# LiDAR place descriptor (Scan Context), the visual bag of binary words, and the pairwise
# consistency of loop candidates (PCM). No solver, no OpenCV: descriptors are plain arrays.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
fieldslam_add_library(frontends_loop SOURCES ${sources})
target_link_libraries(fieldslam_frontends_loop PUBLIC fieldslam::core fieldslam::frontends_api
                      Eigen3::Eigen)
# The ring-key kd-tree of Scan Context: nanoflann, header-only (Debian's libnanoflann-dev),
# included by scan_context.cpp only.
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
target_include_directories(fieldslam_frontends_loop SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
