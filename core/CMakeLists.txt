fieldslam_add_library(core SOURCES
  atomic_file.cpp
  config.cpp
  config_yaml.cpp
  counters.cpp
  error.cpp
  geodesy.cpp
  keyframe_data.cpp
  logger.cpp
  memory.cpp
  pose_bus.cpp
  se3.cpp
  strings.cpp)
target_link_libraries(fieldslam_core PUBLIC Eigen3::Eigen yaml-cpp::yaml-cpp Threads::Threads
                                             GeographicLib::GeographicLib)
