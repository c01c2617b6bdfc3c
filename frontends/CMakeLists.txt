# Frontends: imu/, lidar/, visual/, gnss/, loop/ (their issues fill this folder).
# Frontends never see Ceres; they turn raw measurements into measurements for the graph.
fieldslam_add_library(frontends SOURCES
  gnss/geo_alignment.cpp
  gnss/gnss_frontend.cpp
  imu/imu_frontend.cpp
  imu/imu_preintegrator.cpp
  imu/motion_initializer.cpp
  imu/static_initializer.cpp
  odometry/odometry_frontend.cpp)
target_link_libraries(fieldslam_frontends PUBLIC fieldslam::core)
add_subdirectory(lidar)
target_link_libraries(fieldslam_frontends INTERFACE fieldslam::frontends_lidar)
add_subdirectory(visual)
target_link_libraries(fieldslam_frontends INTERFACE fieldslam::frontends_visual)
