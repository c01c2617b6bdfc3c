fieldslam_add_bench(mappers_bench SOURCES mappers_bench.cpp
                    LIBS fieldslam::mappers fieldslam::io fieldslam::sim)
fieldslam_add_bench(bench_semantic SOURCES bench_semantic.cpp semantic_flight.cpp
                    LIBS fieldslam::mappers fieldslam::io fieldslam::sim)
if(octomap_FOUND)
  fieldslam_add_bench(bench_semantic_octomap SOURCES bench_semantic_octomap.cpp semantic_flight.cpp
                      LIBS fieldslam::mappers fieldslam::io fieldslam::sim octomap)
else()
  message(STATUS "fieldslam: OctoMap not found (liboctomap-dev): bench_semantic_octomap skipped")
endif()
