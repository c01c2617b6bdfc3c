# Trajectory and layer evaluation: association, alignment, APE/RPE, KITTI drift, seed metrics,
# reports. Depends on core and io, plus nlohmann_json.
file(GLOB FIELDSLAM_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
fieldslam_add_library(eval SOURCES ${FIELDSLAM_EVAL_SOURCES})
target_link_libraries(fieldslam_eval PUBLIC fieldslam::core fieldslam::io
                                     PRIVATE nlohmann_json::nlohmann_json)
