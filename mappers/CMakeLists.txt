# Mappers: PoseBus subscribers that build layers from keyframe-anchored data (the mapper
# interface, the host that runs them off the estimator's thread, the registry, and the
# mappers: point_map/, water/, semantic/). Depends on core and io only.
file(GLOB FIELDSLAM_MAPPERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/point_map/*.cpp ${CMAKE_CURRENT_SOURCE_DIR}/water/*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/semantic/*.cpp)
fieldslam_add_library(mappers SOURCES ${FIELDSLAM_MAPPERS_SOURCES})
target_link_libraries(fieldslam_mappers PUBLIC fieldslam::core fieldslam::io
                                        PRIVATE nlohmann_json::nlohmann_json)
