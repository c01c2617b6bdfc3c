# Mappers: PoseBus subscribers that build layers from keyframe-anchored data (the mapper
# interface, the host that runs them off the estimator's thread, the registry, and the
# mappers: point_map/, water/, semantic/, terrain/). Depends on core and io only (+ CGAL and
# nanoflann, header-only, inside terrain/).
file(GLOB FIELDSLAM_MAPPERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/point_map/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/water/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/semantic/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/terrain/*.cpp)
fieldslam_add_library(mappers SOURCES ${FIELDSLAM_MAPPERS_SOURCES})
target_link_libraries(fieldslam_mappers PUBLIC fieldslam::core fieldslam::io
                                        PRIVATE nlohmann_json::nlohmann_json GDAL::GDAL)
# terrain/: the ground mesh is CGAL's 2-D Delaunay triangulation (Debian's libcgal-dev,
# header-only; its exact predicates use GMP), the outlier filter's k-d tree nanoflann's.
find_package(CGAL CONFIG REQUIRED)
# GMP by name as well: a program linking the installed static library needs -lgmp itself.
target_link_libraries(fieldslam_mappers PRIVATE CGAL::CGAL gmpxx gmp)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
target_include_directories(fieldslam_mappers SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
