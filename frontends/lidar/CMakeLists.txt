# LiDAR frontend: preprocessing, voxel local map, scan-to-map ICP, odometry.
fieldslam_add_library(frontends_lidar SOURCES
  degeneracy.cpp
  deskew.cpp
  lidar_frontend.cpp
  lidar_frontend_loop.cpp
  lidar_frontend_map.cpp
  lidar_module.cpp
  lidar_odometry.cpp
  lidar_odometry_recover.cpp
  lidar_odometry_sweep.cpp
  local_map.cpp
  loop_closure.cpp
  map_localizer.cpp
  preprocessor.cpp
  registration.cpp
  relocalizer.cpp
  scan_pair_registration.cpp
  sweep_registration.cpp
  voxel_downsample.cpp
  voxel_hash_map.cpp)
target_link_libraries(fieldslam_frontends_lidar PUBLIC fieldslam::core fieldslam::frontends_api
                      fieldslam::frontends_loop Eigen3::Eigen TBB::tbb)
