# The public C++ API (api/system.hpp): fieldslam as the localization backend of another program.
fieldslam_add_library(api SOURCES saved_map.cpp system.cpp)
target_link_libraries(fieldslam_api PUBLIC fieldslam::core fieldslam::backends
                                    PRIVATE fieldslam::frontends fieldslam::io fieldslam::mappers)
