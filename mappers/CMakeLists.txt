# Mappers: PoseBus subscribers that build layers from keyframe-anchored data (the mapper
# interface, the host that runs them off the estimator's thread, the registry, and the
# mappers: point_map/, water/, semantic/, terrain/, vegetation/). Depends on core and io only
# (+ CGAL and nanoflann, header-only, inside terrain/; PCL in vegetation/plant_*).
file(GLOB FIELDSLAM_MAPPERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/point_map/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/water/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/semantic/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/terrain/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/vegetation/*.cpp)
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
# vegetation/plant_*: PCL (Debian's libpcl-dev) for the voxel grid, the RANSAC plane, the radius
# outlier filter and the Euclidean clustering; only those component libraries are linked (the
# full PCL_LIBRARIES drags in VTK). Debian's PCLConfig asks for MPI::MPI_C through its HDF5/VTK
# chain, which no component used here needs: an empty target stands in for it.
if(NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif()
find_package(PCL 1.12 REQUIRED COMPONENTS common search kdtree octree sample_consensus filters
                                          segmentation)
target_include_directories(fieldslam_mappers SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(fieldslam_mappers PRIVATE pcl_segmentation pcl_filters pcl_sample_consensus
                                                pcl_search pcl_kdtree pcl_octree pcl_common)
